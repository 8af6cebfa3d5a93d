"""Changing models: the fixer, model edits, salvage of damaged files and export."""
