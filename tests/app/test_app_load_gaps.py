"""The probe's gaps between UI frames while a load runs (issue 16): from the end of a frame
that ended busy to the end of the next; the frame taking in the full mesh ends at the
handover, and its drawing of the full mesh is the first full frame."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from celviewer.app import probe
from celviewer.app.probe import LoadFrameGaps


def test_gaps_count_while_busy_and_stop_at_the_handover(monkeypatch: pytest.MonkeyPatch):
    clock = [0.0]
    monkeypatch.setattr(probe.time, "perf_counter", lambda: clock[0])
    job = SimpleNamespace(number=1)
    loader = SimpleNamespace(job=job, busy=True)
    window = SimpleNamespace(state=SimpleNamespace(loader=loader),
                             loading=SimpleNamespace(loaded_at=0.0))
    gaps = LoadFrameGaps()
    for end in (1.0, 1.1, 1.35, 1.4):  # frames ending while the load runs
        clock[0] = end
        gaps.frame_drawn(window)
    assert gaps.longest == pytest.approx(0.25) and gaps.frames == 3 and gaps.full_frame is None
    # the handover frame: the mesh was in at 1.5, its full frame drawn until 4.5
    loader.job, loader.busy, window.loading.loaded_at, clock[0] = None, False, 1.5, 4.5
    gaps.frame_drawn(window)
    assert gaps.longest == pytest.approx(0.25) and gaps.full_frame == pytest.approx(3.0)
    clock[0] = 9.0  # idle frames after the load count nothing
    gaps.frame_drawn(window)
    assert gaps.frames == 4
    # a new job starts afresh
    loader.job, loader.busy, clock[0] = SimpleNamespace(number=2), True, 10.0
    gaps.frame_drawn(window)
    assert (gaps.longest, gaps.frames, gaps.full_frame) == (0.0, 0, None)
