"""Undo and redo over snapshots of the settings tree.

The window does not record each edit. Once per frame, when no widget and no
viewport drag is active ("settled"), it hands the current snapshot to
:meth:`UndoHistory.observe`; a snapshot that differs from the last one becomes
one undo step. So a whole ramp stroke, a light drag or a slider drag is one
step, and every widget is covered without extra code.

A snapshot holds the options with the ``undo`` role (``celviewer.options``): not the
camera, the mesh file or the export options, since moving the view or opening a file is not
something to undo. An undo label names the sections that changed, by the words each section
declares ("ramp edit").
"""

from __future__ import annotations

from typing import Any

from celviewer.options import (
    Settings,
    apply_role_data,
    role_data,
    section_label,
    sections_with,
)

#: The sections of the settings tree that undo covers.
UNDOABLE_SECTIONS = sections_with("undo")

Snapshot = dict[str, Any]


def take_snapshot(settings: Settings) -> Snapshot:
    """A JSON-like copy of the undoable options."""
    return role_data(settings, "undo")


def restore_snapshot(settings: Settings, snapshot: Snapshot) -> None:
    """Put a snapshot's options back into ``settings`` (the rest stays as it is)."""
    restored = apply_role_data(settings, snapshot, "undo", check=False)
    for name in UNDOABLE_SECTIONS:
        setattr(settings, name, getattr(restored, name))


def describe_change(before: Snapshot, after: Snapshot) -> str:
    """A few words naming what differs, for "Undo ramp edit"-style labels."""
    changed = [section_label(name) for name in UNDOABLE_SECTIONS
               if before.get(name) != after.get(name)]
    return " and ".join(changed) if changed else "nothing"


class UndoHistory:
    """Linear history: ``undo`` and ``redo`` stacks around the current snapshot."""

    def __init__(self, initial: Snapshot, limit: int = 200) -> None:
        self.current = initial
        self.limit = limit
        self._undo: list[Snapshot] = []
        self._redo: list[Snapshot] = []

    def observe(self, snapshot: Snapshot) -> bool:
        """Record ``snapshot`` as the new state if it differs; a new edit clears redo."""
        if snapshot == self.current:
            return False
        self._undo.append(self.current)
        del self._undo[:-self.limit]
        self._redo.clear()
        self.current = snapshot
        return True

    def rebase(self, snapshot: Snapshot) -> None:
        """The state is now ``snapshot`` without an undo step (a file opened in its look)."""
        self.current = snapshot

    def undo(self, now: Snapshot) -> Snapshot | None:
        """The state to go back to, or None. ``now`` is the live state, recorded first
        so an edit that has not settled yet is not lost."""
        self.observe(now)
        if not self._undo:
            return None
        self._redo.append(self.current)
        self.current = self._undo.pop()
        return self.current

    def redo(self, now: Snapshot) -> Snapshot | None:
        self.observe(now)
        if not self._redo:
            return None
        self._undo.append(self.current)
        self.current = self._redo.pop()
        return self.current

    @property
    def undo_label(self) -> str | None:
        """What the next undo reverts, e.g. ``"ramp edit"``; None when there is nothing."""
        return describe_change(self._undo[-1], self.current) if self._undo else None

    @property
    def redo_label(self) -> str | None:
        return describe_change(self.current, self._redo[-1]) if self._redo else None
