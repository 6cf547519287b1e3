"""Property tests are reproducible in CI: the profile loaded there draws the same examples
on every run, and a developer's runs draw fresh ones (tests/conftest.py, docs/testing.md)."""

from __future__ import annotations

import pytest
from ci import in_ci
from hypothesis import given, settings
from hypothesis import strategies as st


def _drawn(profile: str) -> list[int]:
    seen: list[int] = []

    @settings(settings.get_profile(profile), max_examples=20, database=None)
    @given(st.integers(0, 2**62))
    def record(value: int) -> None:
        seen.append(value)

    record()
    return seen


def test_the_ci_profile_draws_the_same_examples_every_run() -> None:
    assert _drawn("ci") == _drawn("ci")
    assert settings.get_profile("ci").deadline is None


def test_the_fresh_profile_draws_new_ones() -> None:
    assert _drawn("fresh") != _drawn("fresh")


def test_the_profile_follows_ci(request: pytest.FixtureRequest) -> None:
    chosen = request.config.getoption("hypothesis_profile", None)
    expected = chosen or ("ci" if in_ci() else "fresh")
    assert settings.default.derandomize == settings.get_profile(expected).derandomize
