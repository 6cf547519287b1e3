"""The side panel, its tabs and sections, the menu bar and the overlays: functions of
``(state, actions)`` that never see the window."""
