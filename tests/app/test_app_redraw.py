"""The window's redraw scheduler (app/redraw.py), without a window: a fake clock and a fake
platform event loop stand for time and the OS wait."""

from __future__ import annotations

import threading

from celviewer.app.redraw import MIN_FRAME_SECONDS, SETTLE_FRAMES, RedrawScheduler


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class Loop:
    """Records waits; a wait with a timeout lets that much time pass."""

    def __init__(self, clock: Clock) -> None:
        self.clock, self.waits, self.notified = clock, [], 0

    def step(self, timeout: float | None) -> bool:
        self.waits.append(timeout)
        if timeout is None:
            raise AssertionError("blocked with nothing due")
        self.clock.now += timeout
        return False

    def notify(self) -> None:
        self.notified += 1


def scheduler() -> tuple[RedrawScheduler, Clock, Loop]:
    clock = Clock()
    loop = Loop(clock)
    return RedrawScheduler(clock, loop), clock, loop


def test_nothing_due_after_the_first_frame_means_an_endless_wait():
    redraw, clock, loop = scheduler()
    assert redraw.due == clock.now
    redraw.frame_drawn()
    assert redraw.due is None
    try:
        redraw.wait(clock.now, lambda: None, lambda: False)
    except AssertionError as error:
        assert "blocked" in str(error)
    assert loop.waits == [None]


def test_input_draws_now_and_a_few_frames_more_then_stops():
    redraw, clock, _ = scheduler()
    redraw.frame_drawn()
    redraw.input_arrived()
    frames = 0
    while redraw.due is not None:
        started = clock.now
        redraw.wait(started, lambda: None, lambda: False)
        frames += 1
        redraw.frame_drawn()
    assert frames == SETTLE_FRAMES + 1


def test_frames_are_paced_and_timers_kept():
    redraw, clock, _loop = scheduler()
    redraw.frame_drawn()
    redraw.request(2.0)
    redraw.request(0.0)
    started = clock.now
    redraw.wait(started, lambda: None, lambda: False)
    assert clock.now - started >= MIN_FRAME_SECONDS - 1e-9
    redraw.frame_drawn()
    assert redraw.due == started + 2.0  # the later timer survives the earlier frame


def test_a_request_from_another_thread_wakes_the_wait():
    redraw, _, loop = scheduler()
    thread = threading.Thread(target=redraw.request)
    thread.start()
    thread.join()
    assert loop.notified == 1
    redraw.request()
    assert loop.notified == 1  # the GUI thread is not waiting


def test_a_request_made_while_a_frame_is_drawn_stays_due():
    redraw, clock, _ = scheduler()
    started = clock.now
    clock.now += 0.2  # the frame takes 200 ms; a loader thread asks for a frame meanwhile
    redraw.request()
    redraw.frame_drawn(started)
    assert redraw.due == clock.now


def test_a_playing_uv_animation_asks_for_frames_and_a_still_look_for_none() -> None:
    from celviewer.app.viewport.animation import FRAME_SECONDS, AnimationClock

    redraw, clock, _ = scheduler()
    animation = AnimationClock(clock)
    redraw.frame_drawn()
    clock.now += 2.5
    assert animation.frame(True) == 2.5  # the window's clock, since it opened
    delay = animation.next_frame_in()
    assert delay == FRAME_SECONDS
    redraw.request(delay)
    assert redraw.due == clock.now + FRAME_SECONDS
    redraw.frame_drawn(clock.now + FRAME_SECONDS)
    assert animation.frame(False) == 0.0 and animation.next_frame_in() is None
    assert redraw.due is None  # nothing moves: the window waits for input
