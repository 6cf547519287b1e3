"""The interactive viewer: a moderngl-window + Dear ImGui shell around the core.

Thin by design: the panels and the input logic edit the settings tree, and the core
renderer draws it. ``celviewer.app.launch.run_viewer`` is the entry point. ``window`` owns
the controllers (``loading``, ``viewport``, ``editing``, ``output``, ``documents``: one job
each) and the panels (functions of the state and the action table); nothing imports back,
and the panels see only the state and the action table. docs/architecture.md draws the
layers; tests/test_architecture.py holds them.
"""
