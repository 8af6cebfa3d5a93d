# pre-commit hooks for AVA v1 files (https://pre-commit.com). AVA files are
# binary: `types: [file]` matches them, `types: [text]` would skip them all.
- id: avalint-check
  name: avalint check
  description: Check AVA v1 model files for malformed bytes and broken geometry.
  entry: avalint check --force-exclude
  language: python
  files: '(?i)\.ava$'
  types: [file]
  require_serial: false

- id: avalint-fix
  name: avalint fix
  description: Apply avalint's safe fixes to AVA v1 model files and write their canonical form.
  entry: avalint fix --force-exclude
  language: python
  files: '(?i)\.ava$'
  types: [file]
  require_serial: false
