"""The render core: numpy maths, loaders and the moderngl renderer.

Nothing in this package imports a window or GUI library, so it runs under a
standalone EGL context in tests and in headless export.
"""
