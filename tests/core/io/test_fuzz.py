"""Fuzzing the loaders with mutated real files: byte flips, truncations, deletions, repeats and
splices of the test meshes (Suzanne in every supported format, a textured OBJ with its MTL), of
the bundled ramp files, and of session files (bytes and JSON values).

Only celviewer's own errors may escape (a ``CelviewerError`` with one sentence naming the file),
and no load may take longer than a bound: each load runs on a worker thread that is given
``LOAD_SECONDS``. What loads must also draw: meshes are uploaded and rendered, sessions are
rendered, without an exception or a GL error.

Every corpus must reach both outcomes: some of its mutations load and some are refused (a
fuzz test whose inputs are all refused tests the error path only), and every refusal must name
the file. The examples come from a fixed seed (``FUZZ_SEED``), so a run is the same corpus
everywhere; with ``CI`` set the example database is the committed ``tests/fuzz-examples/``,
read-only (failing examples worth keeping are copied there from ``.hypothesis/``), elsewhere
Hypothesis's own ``.hypothesis/``.

Bounded for CI (about 25 s in all on two cores); ``CELVIEWER_FUZZ_SCALE=10`` runs ten times as
many examples. tests/test_mesh.py fuzzes grammar-generated OBJ, OFF and PLY text; this file
starts from real files instead.
"""

from __future__ import annotations

import collections
import contextlib
import io
import json
import os
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st
from hypothesis.database import DirectoryBasedExampleDatabase, ReadOnlyDatabase
from PIL import Image

from celviewer.core.errors import CelviewerError, MeshLoadError, RampError, SessionError
from celviewer.core.io import build_render_mesh, load_mesh, read_mesh
from celviewer.core.render.offscreen import render_image
from celviewer.core.shading.ramp import load_ramp
from celviewer.options import Settings, settings_problem
from celviewer.session import load_session, save_session

from paths import DATA, REPO, TESTS

SCALE = float(os.environ.get("CELVIEWER_FUZZ_SCALE", "1"))
#: A load of one of these small files takes milliseconds; far longer means it hangs.
LOAD_SECONDS = 20.0

T = TypeVar("T")

#: The seed of every fuzz test's examples: the same corpus on every machine and every run.
FUZZ_SEED = 20261215
#: The committed example database CI replays (read-only).
EXAMPLES = TESTS / "fuzz-examples"

#: What the examples did, per test ("loaded" or "refused"); each test asserts both happened.
#: Printed with CELVIEWER_FUZZ_REPORT=1.
OUTCOMES: collections.Counter[tuple[str, str]] = collections.Counter()


def event(outcome: str) -> None:
    OUTCOMES[(os.environ.get("PYTEST_CURRENT_TEST", "?").split(" ")[0], outcome)] += 1


@pytest.fixture(scope="module", autouse=True)
def _report() -> Iterator[None]:
    yield
    if os.environ.get("CELVIEWER_FUZZ_REPORT"):
        for (test, outcome), count in sorted(OUTCOMES.items()):
            print(f"\n{test}: {count} {outcome}", end="")


def bounded(work: Callable[[], T], seconds: float = LOAD_SECONDS) -> T:
    """``work()`` on a worker thread; fails the test if it has not finished in ``seconds``.
    Whatever ``work`` raises is raised here."""
    outcome: dict[str, Any] = {}

    def run() -> None:
        try:
            outcome["value"] = work()
        except BaseException as error:  # handed to the test thread
            outcome["error"] = error

    worker = threading.Thread(target=run, name="fuzz-load", daemon=True)
    worker.start()
    worker.join(seconds)
    if worker.is_alive():
        pytest.fail(f"the load did not finish within {seconds:g} s (it hangs)")
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


def examples(count: int) -> int:
    return max(1, round(count * SCALE))


def assert_both_outcomes() -> None:
    """The current test's corpus gave at least one load and one refusal."""
    test = os.environ.get("PYTEST_CURRENT_TEST", "?").split(" ")[0]
    loaded, refused = OUTCOMES[(test, "loaded")], OUTCOMES[(test, "refused")]
    assert loaded > 0 and refused > 0, \
        f"the corpus should yield loads and refusals; it gave {loaded} and {refused}"


# --- seeds -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def seeds(tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    """Suzanne (968 triangles, with normals) in every format, and a textured OBJ's parts."""
    folder = tmp_path_factory.mktemp("seeds")
    suzanne = trimesh.load(DATA / "meshes" / "suzanne.obj", process=False, force="mesh")
    out: dict[str, bytes] = {".obj": (DATA / "meshes" / "suzanne.obj").read_bytes()}
    exports = {".ply": {"encoding": "binary"}, "ascii.ply": {"encoding": "ascii"},
               ".stl": {}, "ascii.stl": {"file_type": "stl_ascii"}, ".off": {}, ".glb": {}}
    for key, options in exports.items():
        suffix = key if key.startswith(".") else "." + key.split(".")[1]
        data = suzanne.export(file_type=options.pop("file_type", suffix[1:]), **options)
        out[key] = data.encode() if isinstance(data, str) else data
    gltf = trimesh.exchange.gltf.export_gltf(trimesh.Scene(suzanne), embed_buffers=True)
    out[".gltf"] = gltf["model.gltf"]
    out["painted.ply"] = (DATA / "golden" / "suzanne-painted.ply").read_bytes()
    # a textured OBJ: the OBJ, its MTL and a small PNG, each mutated on its own
    uv = np.random.default_rng(2).random((len(suzanne.vertices), 2))
    image = Image.fromarray(np.random.default_rng(3).integers(0, 255, (16, 16, 3), np.uint8))
    textured = trimesh.Trimesh(suzanne.vertices, suzanne.faces, process=False,
                               visual=trimesh.visual.TextureVisuals(uv=uv, image=image))
    textured.export(folder / "skin.obj")
    for path in folder.iterdir():
        out[{".obj": "skin.obj", ".mtl": "skin.mtl", ".png": "skin.png"}[path.suffix]] = \
            path.read_bytes()
    return out


# --- mutations ---------------------------------------------------------------------------------

_NASTY = [b"nan", b"-inf", b"1e400", b"-1", b"0", b"4294967295", b"99999999999999999999",
          b"\xff\xfe", b"\x00" * 4, b"\n", b"}", b"{", b"[", b"\"", b"/", b"../../x.bin"]


@st.composite
def mutations(draw: st.DrawFn, data: bytes, others: list[bytes]) -> bytes:
    """``data`` changed in one to four ways; half the time only gently, by bit flips, which
    keep a binary file's layout, or inserted whitespace, which keeps a text file's grammar
    (both reach the code after parsing)."""
    out = bytearray(data)
    gentle = draw(st.booleans())
    kinds = ["flip", "space"] if gentle else ["flip", "truncate", "delete", "repeat", "splice",
                                              "nasty", "random"]
    for _ in range(draw(st.integers(1, 4))):
        size = len(out)
        at = draw(st.integers(0, max(size - 1, 0)))
        kind = draw(st.sampled_from(kinds))
        if kind == "flip" and size:
            for _ in range(draw(st.integers(1, 8))):
                spot = draw(st.integers(0, size - 1))
                out[spot] ^= 1 << draw(st.integers(0, 7))
        elif kind == "truncate":
            del out[at:]
        elif kind == "delete":
            del out[at:at + draw(st.integers(1, 512))]
        elif kind == "repeat":
            out[at:at] = out[at:at + draw(st.integers(1, 512))]
        elif kind == "splice" and others:
            other = draw(st.sampled_from(others))
            start = draw(st.integers(0, max(len(other) - 1, 0)))
            out[at:at] = other[start:start + draw(st.integers(1, 2048))]
        elif kind == "nasty":
            token = draw(st.sampled_from(_NASTY))
            out[at:at + draw(st.integers(0, 8))] = token
        elif kind == "space":  # whitespace between tokens keeps a text file readable
            out[at:at] = draw(st.sampled_from([b" ", b"\n", b"\t"]))
        elif kind == "random":
            out[at:at] = draw(st.binary(min_size=1, max_size=64))
    return bytes(out)


def _fuzz_settings(count: int) -> Callable[[T], T]:
    """``count`` examples from ``FUZZ_SEED``, with the example database described above."""
    database = (ReadOnlyDatabase(DirectoryBasedExampleDatabase(EXAMPLES))
                if os.environ.get("CI") else settings.default.database)
    chosen = settings(max_examples=examples(count), deadline=None, database=database,
                      suppress_health_check=[HealthCheck.function_scoped_fixture,
                                             HealthCheck.too_slow, HealthCheck.data_too_large])

    def apply(test: T) -> T:
        return seed(FUZZ_SEED)(chosen(test))

    return apply


def _one_sentence(error: CelviewerError, name: str) -> None:
    """A refusal is one sentence that starts with the file's name."""
    event("refused")
    message = str(error)
    assert message.startswith(f"{name}: "), message
    assert "\n" not in message and "Traceback" not in message, message


# --- meshes ------------------------------------------------------------------------------------

MESH_SEEDS = [".obj", ".ply", "ascii.ply", ".stl", "ascii.stl", ".off", ".glb", ".gltf",
              "painted.ply"]


def _draw_loaded(renderer: Any, mesh: Any) -> None:
    event("loaded")
    renderer.set_mesh(mesh)
    quick = Settings()
    quick.view.msaa = 0
    image = render_image(quick, mesh, (24, 24), renderer=renderer)
    assert image.shape == (24, 24, 4)
    assert renderer.ctx.error == "GL_NO_ERROR"


@pytest.mark.parametrize("seed", MESH_SEEDS)
def test_mutated_meshes_fail_cleanly(seed: str, seeds: dict[str, bytes], tmp_path: Path,
                                     renderer: Any) -> None:
    suffix = "." + seed.rsplit(".", 1)[-1]
    others = [data for key, data in seeds.items() if key != seed]

    @_fuzz_settings(50)
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        mutated = data.draw(mutations(seeds[seed], others), label="file")
        path = tmp_path / f"fuzz{suffix}"
        path.write_bytes(mutated)
        try:
            mesh = bounded(lambda: load_mesh(path))
        except MeshLoadError as error:
            _one_sentence(error, path.name)
            return
        assert np.isfinite(mesh.positions).all() and np.isfinite(mesh.normals).all()
        _draw_loaded(renderer, mesh)

    check()
    assert_both_outcomes()


def test_mutated_textured_obj_parts_fail_cleanly(seeds: dict[str, bytes], tmp_path: Path,
                                                 renderer: Any) -> None:
    parts = ["skin.obj", "skin.mtl", "skin.png"]

    @_fuzz_settings(60)
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        target = data.draw(st.sampled_from(parts), label="part")
        for part in parts:
            content = seeds[part]
            if part == target:
                content = data.draw(mutations(content, [seeds[p] for p in parts]), label="bytes")
            (tmp_path / part).write_bytes(content)
        try:
            mesh = bounded(lambda: load_mesh(tmp_path / "skin.obj"))
        except MeshLoadError as error:
            _one_sentence(error, "skin.obj")
            return
        for warning in mesh.source.warnings:
            assert warning.startswith("skin.obj: ") and "\n" not in warning
        _draw_loaded(renderer, mesh)

    check()
    assert_both_outcomes()


def test_mutated_textures_given_by_name_fail_cleanly(seeds: dict[str, bytes],
                                                     tmp_path: Path) -> None:
    (tmp_path / "skin.obj").write_bytes(seeds["skin.obj"].replace(b"mtllib", b"# mtllib"))
    picture = Image.fromarray(np.random.default_rng(4).integers(0, 255, (64, 64, 4), np.uint8))
    # PNG (compressed, checksummed: nearly every change is refused) and BMP (raw pixels: a
    # flipped bit in the pixels still loads), both under the name texture.png
    images = []
    for kind in ("PNG", "BMP"):
        buffer = io.BytesIO()
        picture.save(buffer, format=kind)
        images.append(buffer.getvalue())

    @_fuzz_settings(40)
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        texture = tmp_path / "texture.png"
        image = data.draw(st.sampled_from(images))
        texture.write_bytes(data.draw(mutations(image, [seeds["skin.png"]])))
        try:
            source = bounded(lambda: read_mesh(tmp_path / "skin.obj", texture=texture))
        except MeshLoadError as error:
            _one_sentence(error, "texture.png")
            return
        event("loaded")
        assert source.texture is not None and source.texture.dtype == np.uint8
        build_render_mesh(source)

    check()
    assert_both_outcomes()


# --- ramps -------------------------------------------------------------------------------------

RAMP_SEEDS = sorted((REPO / "assets" / "ramps").iterdir())


@pytest.mark.parametrize("seed", RAMP_SEEDS, ids=[p.name for p in RAMP_SEEDS])
def test_mutated_ramps_fail_cleanly(seed: Path, tmp_path: Path) -> None:
    original = seed.read_bytes()
    others = [p.read_bytes() for p in RAMP_SEEDS if p != seed]

    @_fuzz_settings(40)
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        path = tmp_path / f"fuzz{seed.suffix}"
        path.write_bytes(data.draw(mutations(original, others)))
        try:
            ramp = bounded(lambda: load_ramp(path))
        except RampError as error:
            _one_sentence(error, path.name)
            return
        event("loaded")
        assert 2 <= ramp.count <= 256
        assert ((ramp.texels >= 0) & (ramp.texels <= 1)).all()

    check()
    assert_both_outcomes()


# --- sessions ----------------------------------------------------------------------------------


def _full_session(folder: Path) -> bytes:
    settings = Settings()
    settings.mesh.path = str(DATA / "meshes" / "suzanne.obj")
    settings.lights.append(settings.lights[0].__class__("point", (0.5, 0.5, 1.0), 1.5))
    save_session(settings, folder / "full.json")
    return (folder / "full.json").read_bytes()


_JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-10**6, 10**6)
    | st.sampled_from([0, -1, 1e308, -1e308, 1e-308, 2**53, 10**30, 0.5, 3, 4, 16384, 16385])
    | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=12),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=8), inner,
                                                               max_size=3),
    max_leaves=8)


_EDGE_NUMBERS = [0, -1, 1, 0.0005, 0.5, 1.5, 2, 3, 4, 5, 64, 65, 179.5, 180, 360, 361, 16384,
                 16385, -16385, 10**6 + 1, 1e30, -1e30, 1e308, -1e308, 1e-308, 2**53]
_EDGE_TEXT = ["", " ", "\u0000", "nonexistent.obj", "../../x", "/", "flat", "max", "hull"]


@st.composite
def _edit(draw: st.DrawFn, old: Any) -> Any:
    """A new value for ``old``: usually one of the same type at an edge (a number where a
    number was, a list of another length), sometimes any JSON value."""
    if draw(st.integers(0, 3)) == 0:
        return draw(_JSON_VALUES)
    if isinstance(old, bool):
        return not old
    if isinstance(old, (int, float)):
        return draw(st.sampled_from(_EDGE_NUMBERS) | st.floats(-1e6, 1e6))
    if isinstance(old, str):
        return draw(st.sampled_from(_EDGE_TEXT))
    if isinstance(old, list):
        choice = draw(st.integers(0, 3))
        if choice == 0:
            return []
        if choice == 1:
            return old[:1]
        if choice == 2:
            return old * draw(st.sampled_from([2, 50, 300]))
        return [draw(_edit(item)) for item in old]
    return draw(_JSON_VALUES)


def _field_paths(node: Any, path: tuple = ()) -> list[tuple]:
    """Every field of a session (``("camera", "fov")``, ``("ramp", "texels")``,
    ``("lights", 0, "radius")``), containers included; list items only inside ``lights``."""
    paths = []
    if isinstance(node, dict):
        for key, child in node.items():
            if key not in ("format", "version"):
                paths.append((*path, key))
                paths += _field_paths(child, (*path, key))
    elif isinstance(node, list) and path == ("lights",):
        for index, child in enumerate(node):
            paths.append((*path, index))
            paths += _field_paths(child, (*path, index))
    return paths


@st.composite
def edited_sessions(draw: st.DrawFn, data: dict[str, Any]) -> dict[str, Any]:
    """The session with one to three fields, picked evenly, replaced or removed."""
    edited = json.loads(json.dumps(data))
    for _ in range(draw(st.integers(1, 3))):
        paths = _field_paths(edited)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent: Any = edited
        for key in path[:-1]:
            parent = parent[key]
        if isinstance(parent, dict) and draw(st.integers(0, 6)) == 0:
            del parent[path[-1]]
        else:
            parent[path[-1]] = draw(_edit(parent[path[-1]]))
    return edited


def _check_session(path: Path, renderer: Any, mesh: Any) -> None:
    try:
        loaded = bounded(lambda: load_session(path))
    except SessionError as error:
        _one_sentence(error, path.name)
        return
    event("loaded")
    assert settings_problem(loaded) is None
    if loaded.view.msaa is not None:  # None: the analytic default, already cheap
        loaded.view.msaa = min(loaded.view.msaa, 2)
    image = render_image(loaded, mesh, (20, 16), renderer=renderer)
    assert image.shape == (16, 20, 4)
    assert renderer.ctx.error == "GL_NO_ERROR"


@pytest.fixture(scope="module")
def suzanne() -> Any:
    return load_mesh(DATA / "meshes" / "suzanne.obj")


def test_mutated_session_bytes_fail_cleanly(tmp_path: Path, renderer: Any, suzanne: Any) -> None:
    seeds = [_full_session(tmp_path), (REPO / "assets" / "default-scene.json").read_bytes()]
    renderer.set_mesh(suzanne)

    @_fuzz_settings(80)
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        seed = data.draw(st.sampled_from(seeds))
        path = tmp_path / "fuzz.json"
        path.write_bytes(data.draw(mutations(seed, seeds)))
        _check_session(path, renderer, suzanne)

    check()
    assert_both_outcomes()


def test_edited_session_values_fail_cleanly(tmp_path: Path, renderer: Any, suzanne: Any) -> None:
    """Valid JSON with wrong or missing values: the checks in ``load_session`` must catch
    everything that would not render."""
    seed = json.loads(_full_session(tmp_path))
    renderer.set_mesh(suzanne)

    @_fuzz_settings(200)
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        edited = data.draw(edited_sessions(seed))
        path = tmp_path / "edited.json"
        path.write_text(json.dumps(edited))
        _check_session(path, renderer, suzanne)

    check()
    assert_both_outcomes()


def test_bounded_reports_a_hang() -> None:
    never = threading.Event()
    with pytest.raises(pytest.fail.Exception, match="hangs"):
        bounded(lambda: never.wait(5), seconds=0.2)
    never.set()


# --- structure: glTF documents, OBJ indices, names, odd layouts ----------------------------------

_GLTF_NUMBERS = [0, 1, 2, 3, -1, 7, 255, 65535, 2**31, 2**32 - 1, 10**9, 10**12]


def _glb_parts(data: bytes) -> tuple[dict[str, Any], bytes]:
    json_length = int.from_bytes(data[12:16], "little")
    document = json.loads(data[20:20 + json_length])
    blob_length = int.from_bytes(data[20 + json_length:24 + json_length], "little")
    return document, data[28 + json_length:28 + json_length + blob_length]


def _pack_glb(document: dict[str, Any], blob: bytes, cut: int = 0) -> bytes:
    import struct

    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = (struct.pack("<II", len(text), 0x4E4F534A) + text
            + struct.pack("<II", len(blob), 0x004E4942) + blob)
    body = body[:len(body) - cut] if cut else body
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


@st.composite
def edited_documents(draw: st.DrawFn, document: dict[str, Any]) -> dict[str, Any]:
    """The glTF document with one to three references or sizes changed: a scene's node, a
    node's mesh, an accessor's count, view or offset, a view's offset, length or buffer, a
    buffer's length; or an accessor made sparse."""
    edited = json.loads(json.dumps(document))
    for _ in range(draw(st.integers(1, 3))):
        table = draw(st.sampled_from(["scenes", "nodes", "accessors", "bufferViews", "buffers",
                                      "sparse"]))
        if table == "sparse":
            accessor = draw(st.sampled_from(edited["accessors"]))
            accessor["sparse"] = {"count": draw(st.sampled_from([1, 3, 10**6])), "indices": {
                "bufferView": draw(st.integers(0, 3)), "componentType": 5125},
                "values": {"bufferView": draw(st.integers(0, 3))}}
            if draw(st.booleans()):
                accessor.pop("bufferView", None)
            continue
        item = draw(st.sampled_from(edited[table]))
        key = draw(st.sampled_from({
            "scenes": ["nodes"], "nodes": ["mesh", "children"],
            "accessors": ["count", "bufferView", "byteOffset"],
            "bufferViews": ["byteOffset", "byteLength", "buffer", "byteStride"],
            "buffers": ["byteLength"]}[table]))
        value: Any = draw(st.sampled_from(_GLTF_NUMBERS))
        item[key] = [value] if key in ("nodes", "children") else value
    return edited


def test_edited_gltf_structure_fails_cleanly(seeds: dict[str, bytes], tmp_path: Path,
                                             renderer: Any) -> None:
    """References and sizes that lie: refused with one sentence (before trimesh allocates what
    they claim) or loaded, within the time bound."""
    document, blob = _glb_parts(seeds[".glb"])

    @_fuzz_settings(80)
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        edited = data.draw(edited_documents(document), label="document")
        cut = data.draw(st.sampled_from([0, 0, 0, 3, 9, 100]), label="cut")
        path = tmp_path / "edited.glb"
        path.write_bytes(_pack_glb(edited, blob, cut))
        try:
            mesh = bounded(lambda: load_mesh(path))
        except MeshLoadError as error:
            _one_sentence(error, path.name)
            return
        assert np.isfinite(mesh.positions).all()
        _draw_loaded(renderer, mesh)

    check()
    assert_both_outcomes()


@st.composite
def obj_with_indices(draw: st.DrawFn) -> str:
    """Vertices and faces interleaved, the faces using absolute, relative (negative) and zero
    indices, some of them out of range."""
    lines, vertices = [], 0
    for _ in range(draw(st.integers(2, 12))):
        if draw(st.booleans()) or vertices < 3:
            lines.append(f"v {draw(st.integers(-3, 3))} {draw(st.integers(-3, 3))} "
                         f"{draw(st.integers(-3, 3))}")
            vertices += 1
        else:
            corners = draw(st.lists(st.integers(-8, 8), min_size=3, max_size=4))
            lines.append("f " + " ".join(map(str, corners)))
    return "\n".join(lines) + "\n"


def test_obj_indices_fail_cleanly(tmp_path: Path) -> None:
    @_fuzz_settings(150)
    @given(text=obj_with_indices())
    def check(text: str) -> None:
        path = tmp_path / "indices.obj"
        path.write_text(text)
        try:
            source = bounded(lambda: read_mesh(path))
        except MeshLoadError as error:
            _one_sentence(error, path.name)
            if " 0" in text.replace("\n", " ").split("f", 1)[-1] and "index 0" in str(error):
                assert "invalid OBJ index" in str(error)
            return
        event("loaded")
        assert source.faces.max() < len(source.positions)
        for warning in source.warnings:
            assert warning.startswith("indices.obj: ") and "\n" not in warning

    check()
    assert_both_outcomes()


def test_names_reach_the_terminal_escaped_and_cut(tmp_path: Path) -> None:
    """Whatever a file's name holds, the sentence about it has no control character and a
    bounded length."""
    from celviewer.core.errors import MAX_NAME_CHARS

    @_fuzz_settings(150)
    @given(name=st.text(min_size=1, max_size=400).filter(lambda n: "/" not in n and "\0" not in n
                                                          and n not in (".", "..")))
    def check(name: str) -> None:
        try:
            path = tmp_path / (name + ".obj")
            path.write_bytes(b"not a mesh at all")
        except (OSError, UnicodeEncodeError):
            path = tmp_path / (name + ".obj")  # too long or unencodable: it then is not found
        try:
            bounded(lambda: read_mesh(path))
        except MeshLoadError as error:
            message = str(error)
            assert not any(ord(c) < 32 or 0x7f <= ord(c) < 0xa0 for c in message), repr(message)
            assert len(message) < MAX_NAME_CHARS + 420, message
            event("refused")
        finally:
            with contextlib.suppress(OSError, UnicodeEncodeError):
                path.unlink()

    check()


@st.composite
def odd_layouts(draw: st.DrawFn) -> tuple[str, bytes]:
    """Valid files laid out oddly: a binary STL padded after its last triangle, a text STL with
    whitespace after ``endsolid``, an OFF file with its counts on the keyword line."""
    kind = draw(st.sampled_from(["binary stl", "text stl", "off"]))
    triangles = np.asarray(draw(st.lists(st.lists(st.integers(-5, 5), min_size=9, max_size=9),
                                         min_size=1, max_size=4)), "<f4").reshape(-1, 3, 3)
    triangles[:, 1, 0] += 11  # every triangle has some area
    triangles[:, 2, 1] += 13
    if kind == "binary stl":
        import struct

        rows = b"".join(b"\0" * 12 + t.tobytes() + b"\0\0" for t in triangles)
        data = b"x".ljust(80, b"\0") + struct.pack("<I", len(triangles)) + rows
        return ".stl", data + draw(st.binary(min_size=1, max_size=300))
    if kind == "text stl":
        facets = "".join("facet normal 0 0 0\nouter loop\n" + "".join(
            f"vertex {x} {y} {z}\n" for x, y, z in t) + "endloop\nendfacet\n" for t in triangles)
        padding = draw(st.text(alphabet=" \t\r\n", min_size=1, max_size=20_000))
        return ".stl", f"solid x\n{facets}endsolid x\n{padding}".encode()
    points = triangles.reshape(-1, 3)
    spacing = draw(st.sampled_from([" ", "\t", "  "]))
    text = f"OFF{spacing}{len(points)} {len(triangles)} 0\n"
    text += "".join(f"{x} {y} {z}\n" for x, y, z in points)
    text += "".join(f"3 {3 * i} {3 * i + 1} {3 * i + 2}\n" for i in range(len(triangles)))
    return ".off", text.encode()


def test_odd_but_valid_layouts_load(tmp_path: Path) -> None:
    @_fuzz_settings(60)
    @given(case=odd_layouts())
    def check(case: tuple[str, bytes]) -> None:
        suffix, data = case
        path = tmp_path / f"odd{suffix}"
        path.write_bytes(data)
        source = bounded(lambda: read_mesh(path))
        event("loaded")
        assert len(source.faces) >= 1
        assert len(source.warnings) <= 1

    check()
