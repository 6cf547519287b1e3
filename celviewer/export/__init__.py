"""Export for sharing, above ``core``: turntables, frame sequences, animated pictures and
videos, batches of meshes in worker processes, and comparison sheets of looks.

``plan`` names every file a call will write (checked before anything is written),
``turntable`` turns the camera, ``sheet`` composes variants into one picture, ``writers``
encodes each output format atomically, ``jobs`` renders one mesh's outputs and ``batch``
runs jobs in a process pool. The CLI (``celviewer render``) and the window build on these.
"""
