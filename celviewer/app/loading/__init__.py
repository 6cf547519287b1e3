"""Meshes loaded off the GL thread: the loader's steps on a thread or in a child process, the
upload spread over frames, reload on change and the work derived from a mesh."""
