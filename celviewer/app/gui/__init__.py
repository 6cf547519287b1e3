"""Dear ImGui on the pyglet window: events in (platform), draw lists out (renderer), the
theme, file dialogs and the small widgets everything else draws with. Imports no other app
module."""
