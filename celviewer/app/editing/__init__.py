"""Edits of the look beyond the panels' widgets: undo and redo."""
