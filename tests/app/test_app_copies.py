"""The loader's simplified copies for moving frames (app/loading/loader.py, issues 16 and 29):
above the triangle budget a first copy and a coarser one of a third of the budget; between a
third of the budget and the budget, only the coarser one; from a sixth of the budget to a
third, a coarser one of a third of the mesh; below, none."""

from __future__ import annotations

import time

import pytest
from test_app_loader import loading_threads

from celviewer.app.loading.loader import MeshLoader
from celviewer.core.io import load_mesh

from paths import DATA

BUNNY = DATA / "golden" / "bunny.ply"
HELMET = DATA / "gltf" / "flighthelmet" / "FlightHelmet.gltf"


def _copies(budget: int, until: int | None = None, wait: float = 300.0) -> dict[int, int]:
    """Copy level -> triangles, for the bunny loaded with ``budget``. With ``until``, as soon
    as that level has arrived: the copies are made in order, the coarser one last, so every
    copy before it is in by then (a loaded machine may take seconds over the coarser copy
    after the full mesh). Without, once the load and its loading thread are done."""
    loader = MeshLoader(triangle_budget=budget, process_bytes=10 ** 12)
    loader.open(str(BUNNY), None, 60.0)
    deadline, copies, done = time.monotonic() + wait, {}, False
    while time.monotonic() < deadline:
        done = loader.poll() is not None or done
        copy = loader.poll_reduced()
        if copy is not None:
            copies[copy[2]] = copy[1].triangle_count
            if copy[2] == until:
                return copies
        elif until is None and done and not loader.busy and not loading_threads():
            # the copies are made on the loading thread after the full mesh: once it has
            # ended, every copy it made is queued
            while (copy := loader.poll_reduced()) is not None:
                copies[copy[2]] = copy[1].triangle_count
            return copies
        time.sleep(0.02)
    raise AssertionError(f"the load did not finish (copies so far: {copies})")


@pytest.fixture(scope="module")
def bunny_triangles() -> int:
    return load_mesh(BUNNY).triangle_count


def test_above_the_budget_a_first_copy_and_a_coarser_one(bunny_triangles):
    copies = _copies(budget=bunny_triangles // 4, until=2)
    assert sorted(copies) == [1, 2]
    assert copies[1] <= bunny_triangles // 4 and copies[2] <= bunny_triangles // 12
    assert copies[2] < copies[1] / 2


def test_within_the_budget_only_the_coarser_copy_and_small_meshes_none(bunny_triangles):
    copies = _copies(budget=bunny_triangles + 10, until=2)
    assert list(copies) == [2] and copies[2] <= (bunny_triangles + 10) // 3
    # a third to a sixth of the budget: a coarser copy of a third of the mesh
    copies = _copies(budget=3 * bunny_triangles + 10)
    assert list(copies) == [2] and bunny_triangles // 4 < copies[2] <= bunny_triangles // 3
    assert _copies(budget=6 * bunny_triangles + 10) == {}


def test_the_mesh_and_its_copies_arrive_with_the_default_lines():
    """The boundary lines (on by default) are found on the loading side: the first frame
    does not find them on the GL thread, and the window's derived work has nothing to do,
    so no second full frame follows the load."""
    from celviewer.app.loading.loader import open_steps
    from celviewer.core.geometry.lines import missing, ready_edges
    from celviewer.options import Settings

    meshes = [value for kind, value in open_steps(str(BUNNY), None, 60.0, "+y", 20_000)
              if kind in ("mesh", "reduced", "coarse")]
    assert len(meshes) == 3
    for mesh in meshes:
        assert ready_edges(mesh, "boundary") is not None
        assert not missing(mesh, Settings())


def test_a_textured_multi_material_asset_moves_with_a_copy_that_keeps_its_materials():
    """Flight Helmet (95k triangles, six textured materials, one blended): below a third of
    the default budget, a coarser copy of a third of the mesh, each material still drawn
    with its own texture."""
    from celviewer.core.geometry.simplify import TRIANGLE_BUDGET

    loader = MeshLoader(triangle_budget=TRIANGLE_BUDGET, process_bytes=10 ** 12)
    loader.open(str(HELMET), None, 60.0)
    deadline, copy = time.monotonic() + 120, None
    while time.monotonic() < deadline and copy is None:
        loader.poll()
        copy = loader.poll_reduced()
        time.sleep(0.02)
    assert copy is not None and copy[2] == 2
    coarse = copy[1]
    assert 94_722 // 4 < coarse.triangle_count <= 94_722 // 3
    materials = coarse.source.materials
    assert [m.name for m in materials] == ["LensesMat", "LeatherPartsMat", "MetalPartsMat",
                                           "GlassPlasticMat", "RubberWoodMat", "HoseMat"]
    assert all(m.texture is not None for m in materials) and coarse.uvs is not None
    assert sorted(index for index, _, _ in coarse.source.material_spans) == list(range(6))
