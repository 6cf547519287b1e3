"""Prepared meshes through the cache (core/io/prepared.py): a reopened file is read back, not
rebuilt, and comes back equal field by field; anything its arrays were made from that changes
(the file, a texture or MTL it reads, a file it missed appearing, the settings, the code)
makes it read and built again."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from materialfixtures import Quad, checker, solid, write_glb, write_two_material_obj

from celviewer.core.cache import ArrayCache
from celviewer.core.geometry.lines import line_edges
from celviewer.core.io import load_mesh
from celviewer.core.io import prepared as prepared_module
from celviewer.core.io.prepared import copy_key, load_prepared, mesh_key, pack, unpack
from celviewer.core.meshdata import RenderMesh


def equal(a: object, b: object, where: str = "mesh") -> None:
    """Recursive equality of meshes, sources and materials, field by field."""
    if dataclasses.is_dataclass(a):
        assert type(a) is type(b), where
        for f in dataclasses.fields(a):
            if f.name in ("cache_key",):
                continue
            equal(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        assert isinstance(a, np.ndarray) and isinstance(b, np.ndarray), where
        assert a.dtype == b.dtype and a.shape == b.shape, where
        assert np.array_equal(a, b, equal_nan=True), where
    elif isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            equal(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            equal(a[k], b[k], f"{where}[{k!r}]")
    else:
        assert a == b and type(a) is type(b), f"{where}: {a!r} != {b!r}"


def fresh(path: Path, **settings) -> RenderMesh:
    """``load_mesh`` and the default line type's edges, as ``load_prepared`` gives them."""
    mesh = load_mesh(path, **settings)
    line_edges(mesh, "boundary")
    return mesh


def counting_builds(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The paths read_mesh is called with from here on."""
    import celviewer.core.io.reading as reading

    calls: list[str] = []
    original = reading.read_mesh

    def read_mesh(path, texture=None):
        calls.append(str(path))
        return original(path, texture)

    monkeypatch.setattr(reading, "read_mesh", read_mesh)
    return calls


@pytest.fixture
def spot_copy(tmp_path: Path, meshes_dir: Path) -> Path:
    folder = tmp_path / "spot"
    folder.mkdir()
    for name in ("spot.obj", "spot_texture.png"):
        (folder / name).write_bytes((meshes_dir / name).read_bytes())
    return folder / "spot.obj"


def test_a_reopened_mesh_equals_a_fresh_load(tmp_path: Path, meshes_dir: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    cache = ArrayCache(tmp_path / "cache")
    reads = counting_builds(monkeypatch)
    for name in ("fandisk.obj", "suzanne.obj"):
        path = meshes_dir / name
        first = load_prepared(path, cache=cache)
        second = load_prepared(path, cache=cache)
        assert reads.count(str(path)) == 1  # read once, then from the cache
        new = fresh(path)
        equal(first, second)
        equal(new, second)
        assert second.cache_key is not None and second.cache_key == first.cache_key
        # shared arrays stay shared: no copy per field
        assert (second.positions is second.source.positions) == \
            (new.positions is new.source.positions)
    assert cache.stats.hits == 2


def test_textures_and_materials_come_back(tmp_path: Path, spot_copy: Path) -> None:
    cache = ArrayCache(tmp_path / "cache")
    texture = spot_copy.with_name("spot_texture.png")
    first = load_prepared(spot_copy, texture=texture, cache=cache)
    second = load_prepared(spot_copy, texture=texture, cache=cache)
    assert cache.stats.hits == 1
    equal(first, second)
    assert second.texture is not None and second.source.materials[0].texture is second.texture

    glb = write_glb(tmp_path / "quads.glb", [
        Quad((-0.6, 0, 0), texture=checker(), alpha_mode="MASK", alpha_cutoff=0.3,
             double_sided=False, name="cut", sampler={"magFilter": 9728, "wrapS": 33071}),
        Quad((0.6, 0, 0), color=(0.2, 0.4, 0.6, 1.0), name="plain")])
    equal(load_prepared(glb, cache=cache), load_prepared(glb, cache=cache))
    assert cache.stats.hits == 2


def test_a_changed_file_is_read_again(tmp_path: Path, meshes_dir: Path) -> None:
    cache = ArrayCache(tmp_path / "cache")
    path = tmp_path / "mesh.obj"
    path.write_bytes((meshes_dir / "suzanne.obj").read_bytes())
    before = load_prepared(path, cache=cache)
    path.write_bytes((meshes_dir / "fandisk.obj").read_bytes())
    after = load_prepared(path, cache=cache)
    assert cache.stats.hits == 0
    assert after.triangle_count != before.triangle_count
    equal(fresh(path), after)


@pytest.mark.parametrize("change", ["texture", "mtl", "missing texture appears"])
def test_a_file_the_mesh_reads_changing_makes_it_read_again(tmp_path: Path, change: str) -> None:
    cache = ArrayCache(tmp_path / "cache")
    folder = tmp_path / "model"
    folder.mkdir()
    path = write_two_material_obj(folder, solid((255, 0, 0, 255)), solid((0, 0, 255, 255)))
    if change == "missing texture appears":
        (folder / "right.png").unlink()
    first = load_prepared(path, cache=cache)
    assert load_prepared(path, cache=cache) is not None and cache.stats.hits == 1
    if change == "texture":
        (folder / "left.png").write_bytes(
            (folder / "right.png").read_bytes() if (folder / "right.png").exists() else b"")
    elif change == "mtl":
        mtl = folder / "two.mtl"
        mtl.write_text(mtl.read_text().replace("Kd 1 1 1", "Kd 0.5 0.5 0.5", 1))
    else:
        from materialfixtures import png_bytes

        (folder / "right.png").write_bytes(png_bytes(solid((0, 255, 0, 255))))
    again = load_prepared(path, cache=cache)
    assert cache.stats.hits == 1, "a stale entry was used"
    equal(load_mesh(path).source, again.source, "source")
    with pytest.raises(AssertionError):
        equal(first.source.materials, again.source.materials)


def test_settings_and_code_are_part_of_the_key(tmp_path: Path, meshes_dir: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    path = meshes_dir / "fandisk.obj"
    key = mesh_key(path).text
    assert mesh_key(path, crease_angle=30.0).text != key
    assert mesh_key(path, up="+z").text != key
    assert mesh_key(path, texture=meshes_dir / "spot_texture.png").text != key
    assert mesh_key(meshes_dir / "suzanne.obj").text != key
    monkeypatch.setattr(prepared_module, "code_version", lambda *packages: "another build")
    assert mesh_key(path).text != key
    cache = ArrayCache(tmp_path)
    up = load_prepared(path, up="+z", cache=cache)
    equal(fresh(path, up="+z"), up)
    assert load_prepared(path, cache=cache).positions.tolist() != up.positions.tolist()
    assert cache.stats.hits == 0


def test_a_damaged_entry_is_rebuilt(tmp_path: Path, meshes_dir: Path) -> None:
    cache = ArrayCache(tmp_path)
    path = meshes_dir / "fandisk.obj"
    load_prepared(path, cache=cache)
    entry = cache.path_for(mesh_key(path).text)
    data = bytearray(entry.read_bytes())
    data[len(data) // 2] ^= 0xFF
    entry.write_bytes(bytes(data))
    equal(fresh(path), load_prepared(path, cache=cache))
    assert cache.stats.refused == 1 and cache.stats.hits == 0
    assert load_prepared(path, cache=cache) is not None and cache.stats.hits == 1


def test_a_mesh_holding_what_cannot_be_kept_is_not_cached(tmp_path: Path,
                                                          meshes_dir: Path) -> None:
    mesh = load_mesh(meshes_dir / "suzanne.obj")
    mesh.source.warnings.append(object())  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        pack(mesh)
    arrays, packed = pack(load_mesh(meshes_dir / "suzanne.obj"))
    assert isinstance(unpack(arrays, packed), RenderMesh)


def test_copies_are_keyed_by_their_mesh(tmp_path: Path, meshes_dir: Path) -> None:
    mesh = load_prepared(meshes_dir / "suzanne.obj", cache=ArrayCache(tmp_path))
    assert copy_key(mesh, "reduced", 100) != copy_key(mesh, "reduced", 200)
    assert copy_key(mesh, "reduced", 100) != copy_key(mesh, "coarse", 100)
    mesh.cache_key = None
    assert copy_key(mesh, "reduced", 100) is None


def test_a_reopened_mesh_needs_no_mesh_reader(tmp_path: Path, meshes_dir: Path) -> None:
    """On a hit nothing is parsed: trimesh (and the readers) are not even imported."""
    script = (
        "import sys\n"
        "from pathlib import Path\n"
        "from celviewer.core.cache import ArrayCache\n"
        "from celviewer.core.io.prepared import load_prepared\n"
        f"mesh = load_prepared({str(meshes_dir / 'spot.obj')!r}, cache=ArrayCache("
        f"Path({str(tmp_path)!r})))\n"
        "print(mesh.triangle_count, 'trimesh' in sys.modules)\n")
    runs = [subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                           timeout=300, check=True).stdout.split() for _ in range(2)]
    assert runs[0][1] == "True" and runs[1] == [runs[0][0], "False"]
