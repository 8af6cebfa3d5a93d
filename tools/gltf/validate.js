#!/usr/bin/env node
// Validate glTF 2.0 files with the Khronos glTF-Validator and print its reports as one JSON object,
// file path -> report, on standard output. Many files are validated in one process:
//   node validate.js a.glb b.gltf ...
// A file may not refer to anything outside itself: every external resource is refused.
"use strict";

const fs = require("fs");
const validator = require("gltf-validator");

async function validate(path) {
  const bytes = new Uint8Array(fs.readFileSync(path));
  return validator.validateBytes(bytes, {
    uri: path,
    maxIssues: 0,
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri} refused`)),
  });
}

async function main(paths) {
  if (paths.length === 0) {
    process.stderr.write("usage: node validate.js FILE...\n");
    process.exit(2);
  }
  const reports = {};
  for (const path of paths) {
    reports[path] = await validate(path);
  }
  process.stdout.write(JSON.stringify(reports) + "\n");
}

main(process.argv.slice(2)).catch((error) => {
  process.stderr.write(`${error.stack || error}\n`);
  process.exit(2);
});
