"""The moderngl renderer: camera matrices, the passes and their shaders (``shaders/``), and the
offscreen target for headless export and tests."""
