"""The render core: mesh files (``io``), the render-mesh build (``geometry``), shading maths
(``shading``) and the moderngl renderer (``render``); see docs/architecture.md.

Nothing in this package imports a window or GUI library, so it runs under a
standalone EGL context in tests and in headless export.
"""
