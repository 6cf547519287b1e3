"""Shading maths on the CPU: the ramp (article 2.2), lights and their combination (2.3, 6), and
the outline candidates (2.4). numpy only; the renderer uploads what these compute."""
