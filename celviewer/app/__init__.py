"""The interactive viewer: a moderngl-window + Dear ImGui shell around the core.

Thin by design: the panels and the input logic edit the settings tree, and the
core renderer draws it. ``celviewer.app.launch.run_viewer`` is the entry point.
``window`` imports ``panels``, which import ``actions`` and ``state``; nothing
imports back, and the panels see only the state and the action table.
"""
