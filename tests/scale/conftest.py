"""The scale tests use the command-line tests' helpers (``tests.cli.cli_helpers``); ``project`` and
``invoke`` are tests/conftest.py's."""
