"""The subcommands of ``avalint``, one module each, imported only when they run (see ``avalint.cli``)."""
