"""Turntable views: the camera and lights turned around the up axis, one full turn.

A turntable turns the model in front of a fixed camera and fixed lights. Lights here live
in the mesh's space, so orbiting the camera alone would carry the lit side around with the
model; the lights are turned with the camera instead, which is the same picture as turning
the model under them.
"""

from __future__ import annotations

import dataclasses
import math

from celviewer.options import Settings

MAX_FRAMES = 10000


def turntable_angles(count: int) -> list[float]:
    """Azimuth offsets in degrees: frame ``k`` at ``360 k / count``, so the last frame is
    one step before the first and the loop is seamless."""
    return [360.0 * k / count for k in range(count)]


def _turn(vector: tuple[float, float, float], degrees: float,
          centre: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> tuple[float, float, float]:
    """``vector`` turned by ``degrees`` around the vertical axis through ``centre``, in the
    sense the camera's azimuth turns (+Z toward +X)."""
    a = math.radians(degrees)
    x, y, z = (v - c for v, c in zip(vector, centre, strict=True))
    turned = (x * math.cos(a) + z * math.sin(a), y, -x * math.sin(a) + z * math.cos(a))
    return tuple(t + c for t, c in zip(turned, centre, strict=True))  # type: ignore[return-value]


def turned_settings(settings: Settings, degrees: float) -> Settings:
    """A copy of ``settings`` seen ``degrees`` further round the turntable."""
    frame = settings.copy()
    camera = frame.camera
    camera.azimuth = (camera.azimuth + degrees + 180.0) % 360.0 - 180.0
    frame.lights = [
        dataclasses.replace(light, vector=_turn(
            light.vector, degrees, camera.target if light.kind == "point" else (0.0, 0.0, 0.0)))
        for light in frame.lights]
    return frame
