"""The files a user opens and saves from the window (meshes, textures, ramps, sessions and
looks) and the viewer's own: the recent-files list and the last session."""
