"""The rule catalog of SPEC §2, one module a rule (installed as ``avalint.rules``)."""
