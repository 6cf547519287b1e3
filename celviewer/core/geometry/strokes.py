"""Strokes: the edges a line type draws from one view, chained into polylines.

The GPU path (``core/render/lines.py``, the silhouette shader) draws every edge as a quad of
its own and decides facing per edge. Tapered ends and width curves need more: which edges
follow one another, and how far along its stroke each end lies. This module finds, for one
view and on the CPU, the edges of a type that face the camera as the shaders decide it
(:func:`silhouette_edges`, :func:`visible_edges`), and chains them (:func:`chain`):
connected edges of one type and one look, through vertices where exactly two of them meet
and turn by at most the split angle, so an open chain has two ends. Everything is
vectorised: chaining is list ranking by pointer jumping (``log2`` of the longest stroke
steps over all edges at once), not a walk.

Occlusion is not decided here: drawn strokes are depth-tested like every line, and the SVG
writer samples the rendered depth buffer along them (``export/svg.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from celviewer.core.meshdata import RenderMesh


@dataclass
class EdgeSet:
    """Edges one type draws from one view: their ends in world space, the face each lies on
    (its width curve reads the face's vertex colours and uvs) and, for one-sided lines (the
    silhouette, open boundaries), the point of that face the line's quad faces away from."""

    points: np.ndarray  # (S, 2, 3) float64
    faces: np.ndarray  # (S,) int64
    inside: np.ndarray | None = None  # (S, 3) float64

    def __len__(self) -> int:
        return len(self.points)

    def take(self, keep: np.ndarray) -> EdgeSet:
        return EdgeSet(self.points[keep], self.faces[keep],
                       None if self.inside is None else self.inside[keep])


def clip_points(points: np.ndarray, view_projection: np.ndarray) -> np.ndarray:
    """World points (..., 3) to clip space (..., 4)."""
    flat = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    clip = flat @ view_projection[:3, :3].T.astype(np.float64) + view_projection[:3, 3]
    w = flat @ view_projection[3, :3].astype(np.float64) + view_projection[3, 3]
    return np.concatenate([clip, w[:, None]], axis=1).reshape(*np.shape(points)[:-1], 4)


def to_screen(clip: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Clip-space points to window pixels, origin bottom-left as the shaders' ``to_screen``."""
    w = np.where(np.abs(clip[..., 3]) < 1e-12, 1e-12, clip[..., 3])
    pixels: np.ndarray = (clip[..., :2] / w[..., None] * 0.5 + 0.5) * \
        np.asarray(size, dtype=np.float64)
    return pixels


def _signed_area(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Twice the signed screen area of (a, b, c), as ``outline_edge.glsl``'s."""
    result: np.ndarray = (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - \
        (c[..., 0] - a[..., 0]) * (b[..., 1] - a[..., 1])
    return result


def silhouette_edges(mesh: RenderMesh, view_projection: np.ndarray, size: tuple[int, int],
                     open_edges: bool | np.ndarray = True,
                     faces: np.ndarray | None = None) -> EdgeSet:
    """The silhouette's edges from this view, as ``outline_silhouette.geom`` finds them: each
    edge of a front-facing triangle whose neighbour across it faces away or lies behind the
    camera, and each open edge where ``open_edges`` (or, an (F,) array, its face's entry)
    says so. ``faces``: only these faces are looked at (the outline's candidates). The quad
    lies outside the front face."""
    clip = clip_points(mesh.positions, view_projection)
    screen = to_screen(clip, size)
    every = mesh.faces.astype(np.int64)
    tested = np.arange(len(every)) if faces is None else np.asarray(faces, dtype=np.int64)
    corners_ids = every.take(tested, axis=0)
    ahead = clip[:, 3] > 0.0
    corners = screen.take(corners_ids, axis=0)
    front = (ahead.take(corners_ids).all(axis=1)
             & (_signed_area(corners[:, 0], corners[:, 1], corners[:, 2]) > 0.0))
    front_faces = tested.compress(front)
    open_face = np.broadcast_to(np.asarray(open_edges, dtype=bool), (len(every),)) \
        .take(front_faces)
    points, on, inside = [], [], []
    for edge in range(3):
        a = every[front_faces, edge]
        b = every[front_faces, (edge + 1) % 3]
        own = every[front_faces, (edge + 2) % 3]
        across = mesh.adjacency[front_faces, 2 * edge + 1].astype(np.int64)
        is_open = across == own
        away = ~ahead.take(across) | (_signed_area(screen.take(a, axis=0),
                                                   screen.take(across, axis=0),
                                                   screen.take(b, axis=0)) <= 0.0)
        keep = np.where(is_open, open_face, away)
        points.append(np.stack([a.compress(keep), b.compress(keep)], axis=1))
        on.append(front_faces.compress(keep))
        inside.append(own.compress(keep))
    ids = np.concatenate(points)
    positions = np.asarray(mesh.positions, dtype=np.float64)
    return EdgeSet(positions.take(ids, axis=0).reshape(-1, 2, 3),
                   np.concatenate(on).astype(np.int64),
                   positions.take(np.concatenate(inside), axis=0).reshape(-1, 3))


def facing(primitives: np.ndarray, kind: str, view_projection: np.ndarray,
           size: tuple[int, int]) -> np.ndarray:
    """Which edges of line ``kind`` (its (E, 4, 3) ``GL_LINES_ADJACENCY`` primitives,
    ``core/geometry/lines.py``) ``lines.geom`` draws from this view: creases where both
    faces face the camera, material borders where either does, every open edge and every
    intersection segment (in front of the camera)."""
    clip = clip_points(primitives, view_projection)
    screen = to_screen(clip, size)
    ahead = clip[..., 3] > 0.0
    keep: np.ndarray = ahead[:, 1] & ahead[:, 2]
    if kind in ("crease", "material"):
        keep &= ahead[:, 0] & ahead[:, 3]
        front1 = _signed_area(screen[:, 1], screen[:, 2], screen[:, 0]) > 0.0
        front2 = _signed_area(screen[:, 2], screen[:, 1], screen[:, 3]) > 0.0
        keep &= (front1 & front2) if kind == "crease" else (front1 | front2)
    elif kind == "boundary":
        keep &= ahead[:, 0]
    return keep


def visible_edges(primitives: np.ndarray, faces: np.ndarray, kind: str) -> EdgeSet:
    """Primitives of line ``kind`` (those ``facing`` keeps) and the (E, 2) faces beside each
    as an edge set: one-sided (outside its face) for open edges."""
    points = np.asarray(primitives[:, 1:3], dtype=np.float64)
    inside = np.asarray(primitives[:, 0], dtype=np.float64) if kind == "boundary" else None
    return EdgeSet(points, np.asarray(faces)[:, 0].astype(np.int64), inside)


@dataclass
class Chains:
    """Where each edge lies in its stroke. Edge ``s`` is the ``position``-th of stroke
    ``stroke[s]`` (ids are arbitrary), running from its first to its second point when
    ``forward`` (else the other way), ``before`` pixels along the stroke from its start;
    ``length`` is the whole stroke's length in pixels; a ``closed`` stroke has no ends."""

    stroke: np.ndarray
    position: np.ndarray
    forward: np.ndarray
    before: np.ndarray
    length: np.ndarray
    closed: np.ndarray

    def arc(self, lengths: np.ndarray) -> np.ndarray:
        """(S, 2) pixels from the stroke's start to each edge's two points."""
        start = self.before
        end = self.before + lengths
        return np.stack([np.where(self.forward, start, end),
                         np.where(self.forward, end, start)], axis=1)

    def end_distances(self, lengths: np.ndarray) -> np.ndarray:
        """(S, 2) pixels from each edge's two points to the nearer end of its stroke
        (infinite on closed strokes)."""
        along = self.arc(lengths)
        nearer = np.minimum(along, self.length[:, None] - along)
        result: np.ndarray = np.where(self.closed[:, None], np.inf, np.maximum(nearer, 0.0))
        return result

    def subdivide(self, lengths: np.ndarray, pieces: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, Chains]:
        """Edge ``s`` cut into ``pieces[s]`` equal parts: which edge each part comes from, the
        (P, 2) fractions along it of the part's two points, and the parts' chains."""
        owner = np.repeat(np.arange(len(pieces)), pieces)
        first = np.repeat(np.cumsum(pieces) - pieces, pieces)
        index = np.arange(len(owner)) - first
        count = pieces.take(owner).astype(np.float64)
        fractions = np.stack([index / count, (index + 1) / count], axis=1)
        forward = self.forward.take(owner)
        along = np.where(forward, index, pieces.take(owner) - 1 - index)
        part = lengths.take(owner) / count
        chains = Chains(self.stroke.take(owner),
                        self.position.take(owner) * (int(pieces.max(initial=1)) + 1) + along,
                        forward, self.before.take(owner) + along * part,
                        self.length.take(owner), self.closed.take(owner))
        return owner, fractions, chains


def _weld(points: np.ndarray) -> np.ndarray:
    """(S, 2) ids of the edges' ends: equal positions, one id."""
    flat = np.ascontiguousarray(points.reshape(-1, 3))
    _, ids = np.unique(flat.view(np.dtype((np.void, flat.dtype.itemsize * 3))).ravel(),
                       return_inverse=True)
    return ids.reshape(-1, 2).astype(np.int64)


def _links(ids: np.ndarray, points: np.ndarray, labels: np.ndarray,
           split_angle: float) -> np.ndarray:
    """For each edge end (2 s + end), the edge end it continues into (-1: a stroke's end)."""
    count = len(ids)
    key = labels.astype(np.int64).repeat(2) * (int(ids.max()) + 1 if count else 1) + ids.ravel()
    order = np.argsort(key, kind="stable")
    sorted_key = key.take(order)
    starts = np.flatnonzero(np.r_[True, sorted_key[1:] != sorted_key[:-1]])
    sizes = np.diff(np.r_[starts, len(sorted_key)])
    pairs = starts.compress(sizes == 2)
    first, second = order.take(pairs), order.take(pairs + 1)
    partner = np.full(2 * count, -1, dtype=np.int64)
    if split_angle < 180.0 and len(first):
        # the directions leaving the shared vertex: a straight stroke has them opposite
        flat = points.reshape(-1, 3)
        out1 = flat.take(first ^ 1, axis=0) - flat.take(first, axis=0)
        out2 = flat.take(second ^ 1, axis=0) - flat.take(second, axis=0)
        norms = np.linalg.norm(out1, axis=1) * np.linalg.norm(out2, axis=1)
        cosine = np.einsum("ij,ij->i", out1, out2) / np.where(norms > 0, norms, 1.0)
        # turn = 180 - angle(out1, out2) <= split  <=>  cos(angle) <= cos(180 - split)
        smooth = cosine <= math.cos(math.radians(180.0 - split_angle)) + 1e-9
        first, second = first.compress(smooth), second.compress(smooth)
    partner[first] = second
    partner[second] = first
    return partner


def _jump(successor: np.ndarray, weights: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """List ranking by pointer jumping over directed edges: for each node, the sum of the
    (N, k) ``weights`` of every node after it, the last node it reaches, the lowest node
    index ahead of it (itself included) and whether it is on a cycle."""
    count = len(successor)
    nodes = np.arange(count, dtype=np.int64)
    ahead = successor >= 0
    pointer = successor.copy()
    total = np.where(ahead[:, None], weights.take(np.maximum(successor, 0), axis=0), 0.0)
    last = np.where(ahead, successor, nodes)
    lowest = np.where(ahead, np.minimum(nodes, successor), nodes)
    for _ in range(max(1, math.ceil(math.log2(max(count, 2))) + 1)):
        active = pointer >= 0
        if not active.any():
            break
        step = np.maximum(pointer, 0)
        total = total + np.where(active[:, None], total.take(step, axis=0), 0.0)
        last = np.where(active, last.take(step), last)
        lowest = np.where(active, np.minimum(lowest, lowest.take(step)), lowest)
        pointer = np.where(active, pointer.take(step), pointer)
    return total, last, lowest, pointer >= 0


def chain(points: np.ndarray, screen: np.ndarray, labels: np.ndarray | None = None,
          split_angle: float = 180.0) -> Chains:
    """Chain edges ((S, 2, 3) world ``points``, (S, 2, 2) ``screen`` pixels) into strokes:
    edges of one label meeting at a vertex where no other edge of that label does, and
    turning there (in 3D) by at most ``split_angle`` degrees."""
    count = len(points)
    labels = np.zeros(count, dtype=np.int64) if labels is None else np.asarray(labels)
    if not count:
        empty = np.zeros(0, dtype=np.int64)
        return Chains(empty, empty, np.zeros(0, dtype=bool), np.zeros(0), np.zeros(0),
                      np.zeros(0, dtype=bool))
    partner = _links(_weld(points), points, labels, split_angle)
    lengths = np.linalg.norm(screen[:, 1] - screen[:, 0], axis=1)
    # node 2 s runs from point 0 to point 1 and leaves through end 1; node 2 s + 1 the other
    # way. Leaving through an end, a stroke enters the partner end, and runs away from it.
    nodes = np.arange(2 * count, dtype=np.int64)
    successor = partner.take(nodes ^ 1)
    _, _, lowest, cyclic = _jump(successor, np.zeros((2 * count, 1)))
    closed = cyclic[0::2] | cyclic[1::2]
    # cut each closed stroke at the start of its lowest edge, so it is an open one there
    cut_edges = np.unique(lowest.compress(cyclic) // 2)
    for end in (2 * cut_edges, partner.take(2 * cut_edges)):
        partner[end[end >= 0]] = -1
    successor = partner.take(nodes ^ 1)
    weights = np.stack([lengths.repeat(2), np.ones(2 * count)], axis=1)
    after, last, lowest, _ = _jump(successor, weights)
    # the stroke's start: the end edge with the lower index; edges run away from it
    end_forward, end_backward = last[0::2] // 2, last[1::2] // 2
    start = np.minimum(end_forward, end_backward)
    forward = end_backward == start  # running backward from point 0 reaches the start
    behind = np.where(forward[:, None], after[1::2], after[0::2])
    ahead_of = np.where(forward[:, None], after[0::2], after[1::2])
    return Chains(stroke=start, position=behind[:, 1].astype(np.int64), forward=forward,
                  before=behind[:, 0], length=behind[:, 0] + lengths + ahead_of[:, 0],
                  closed=closed)


def taper_pieces(chains: Chains, lengths: np.ndarray, taper: np.ndarray,
                 most: int = 64) -> np.ndarray:
    """How many parts to cut each edge into so that a taper (pixels, per edge) narrows
    smoothly: edges that reach into a taper get parts of about an eighth of it (a one-edge
    stroke would otherwise be 0 wide at both its points, and so not drawn)."""
    near = chains.end_distances(lengths).min(axis=1)
    step = np.maximum(np.asarray(taper, dtype=np.float64) / 8.0, 1.0)
    reaches = (taper > 0) & (near < taper)
    pieces = np.where(reaches, np.clip(np.ceil(lengths / step), 1, most), 1)
    return pieces.astype(np.int64)


def taper_factors(chains: Chains, lengths: np.ndarray, taper: np.ndarray) -> np.ndarray:
    """(S, 2) width factors of the edges' points: 0 at a stroke's ends, rising linearly to 1
    over ``taper`` pixels (per edge; 0: no taper)."""
    distance = chains.end_distances(lengths)
    span = np.asarray(taper, dtype=np.float64)[:, None]
    factors: np.ndarray = np.where(span > 0, np.clip(distance / np.where(span > 0, span, 1.0),
                                                     0.0, 1.0), 1.0)
    return factors


def polylines(points: np.ndarray, chains: Chains) -> list[np.ndarray]:
    """Each stroke's points in order (for vector output): (N, D) arrays, one per stroke; a
    closed stroke repeats its first point at the end."""
    if not len(points):
        return []
    order = np.lexsort((chains.position, chains.stroke))
    ordered = points.take(order, axis=0)
    flip = ~chains.forward.take(order)
    ordered[flip] = ordered[flip][:, ::-1]
    stroke = chains.stroke.take(order)
    breaks = np.flatnonzero(stroke[1:] != stroke[:-1]) + 1
    result = []
    for piece in np.split(ordered, breaks):
        result.append(np.concatenate([piece[:, 0], piece[-1:, 1]]))
    return result
