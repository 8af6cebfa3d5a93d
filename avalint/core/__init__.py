"""The base layer: errors, diagnostics, reading and writing files safely, limits and wording."""
