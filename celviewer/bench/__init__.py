"""``python -m celviewer.bench``: the renderer and loader measured against plain baselines.

A program of its own, never part of the test suite: frame times as ratios to a
plain one-pass lit draw measured in the same run, the cost of edits, file to
first frame against ``trimesh.load``, and f3d side by side. See
``docs/benchmarks.md`` for a run and what the numbers mean.
"""
