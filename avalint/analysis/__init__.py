"""The rule contract, the registry of rules, the engine that runs them, and the facts they share."""
