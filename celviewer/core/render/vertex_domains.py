"""The ramp domain each vertex is lit in, on the per-vertex path: its material's.

The per-vertex path computes one shade buffer for the whole mesh, so a mesh whose materials
index their ramps differently (an MToon avatar's half-Lambert materials beside glTF ones
in the article's ``max(N.L, 0)``) needs each vertex's value in its own material's domain:
where every material has the same domain the buffer is computed in it; where they differ,
in both, each vertex taking its material's (a vertex two such materials share takes the
half-Lambert one; the per-pixel path has no such case).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property

import numpy as np

from celviewer.core.render.frame import Frame
from celviewer.core.render.mesh_gpu import MeshGpu
from celviewer.core.shading.policies import VertexLighting


class MixedDomains:
    """Materials in both domains: which vertices are half-Lambert, worked out only when a
    buffer is recomputed (``vertex_domains`` runs every frame; its key alone decides)."""

    def __init__(self, mesh: MeshGpu, looks: tuple[tuple[int, int, str], ...]) -> None:
        self.mesh, self.looks = mesh, looks

    @cached_property
    def half_lambert(self) -> np.ndarray:
        """A bool per vertex, True where its material's domain is half-Lambert."""
        half = np.zeros(len(self.mesh.mesh.positions), dtype=bool)
        faces = self.mesh.mesh.faces
        for first, count, domain in self.looks:
            if domain == "half-lambert":
                half[faces[first:first + count].ravel()] = True
        return half


Domains = str | MixedDomains


def vertex_domains(mesh: MeshGpu, frame: Frame) -> tuple[object, Domains]:
    """A cache key and the domains: one domain's name where the materials agree, else
    ``MixedDomains``."""
    looks = tuple((draw.part.first, draw.part.count, draw.look.shading.ramp_domain)
                  for draw in frame.looks)
    named = {domain for *_, domain in looks}
    if len(named) <= 1:
        domain = named.pop() if named else frame.settings.shading.ramp_domain
        return domain, domain
    return looks, MixedDomains(mesh, looks)


def in_domains(compute: Callable[[str], np.ndarray], domains: Domains) -> np.ndarray:
    """``compute(domain)``, each vertex's row in its own domain."""
    if isinstance(domains, str):
        return compute(domains)
    return _pick(domains, compute("half-lambert"), compute("clamp"))


def lighting_in_domains(compute: Callable[[str], VertexLighting],
                        domains: Domains) -> VertexLighting:
    """``in_domains`` for each buffer ``policies.vertex_lighting`` fills."""
    if isinstance(domains, str):
        return compute(domains)
    half, clamp = compute("half-lambert"), compute("clamp")
    return VertexLighting(*(None if a is None else _pick(domains, a, b)
                            for a, b in ((half.shade, clamp.shade), (half.rgb, clamp.rgb),
                                         (half.cast, clamp.cast))))


def _pick(domains: MixedDomains, a: np.ndarray | None, b: np.ndarray | None) -> np.ndarray:
    assert a is not None and b is not None
    mask = domains.half_lambert.reshape(-1, *([1] * (a.ndim - 1)))
    return np.where(mask, a, b).astype(a.dtype, copy=False)
