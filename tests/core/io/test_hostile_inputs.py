"""Hostile and broken input: one table of files, each with the sentence it must produce.

Every case is made by the test (nothing large is stored). Each row says what kind of file it
is (a mesh, a texture given with --texture, a ramp, a session), whether it must be refused
(``error``) or load with a warning (``warning``: a mesh whose material names a texture that
cannot be used is shown without it), and a fragment of the one sentence the user gets. Each is
checked through the library call and through ``celviewer render`` (``celviewer.cli.main``):
exit code 2 and one line on stderr for errors, exit code 0 and the warning for warnings.

The cases of ``test_mesh.BAD_FILES``, ``test_ramp.ERROR_CASES`` and
``test_settings.test_bad_session_files_name_the_file_and_the_problem`` are not repeated here.
"""

from __future__ import annotations

import io
import json
import os
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import pytest
from bounded import SECONDS_LIMIT, run_bounded
from PIL import Image

from celviewer.cli import main
from celviewer.core.errors import CelviewerError, MeshLoadError
from celviewer.core.io import load_mesh, preflight, read_mesh
from celviewer.core.shading.ramp import load_ramp
from celviewer.look import load_look
from celviewer.session import load_session

# --- building blocks ---------------------------------------------------------------------------

TRIANGLE = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"
OBJ_WITH_UVS = OBJ.replace("f 1 2 3\nf 2 4 3\n", "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                           "f 1/1 2/2 3/3\nf 2/2 4/4 3/3\n")
PLY_HEADER = ("ply\nformat {fmt} 1.0\nelement vertex {vertices}\nproperty float x\n"
              "property float y\nproperty float z\nelement face {faces}\n"
              "property list uchar int vertex_indices\nend_header\n")


def ply_binary(vertices: list[list[float]], faces: list[list[int]],
               announced: tuple[int, int] | None = None) -> bytes:
    counts = announced or (len(vertices), len(faces))
    body = np.asarray(vertices, "<f4").tobytes()
    for face in faces:
        body += bytes([len(face)]) + np.asarray(face, "<i4").tobytes()
    header = PLY_HEADER.format(fmt="binary_little_endian", vertices=counts[0], faces=counts[1])
    return header.encode() + body


def ply_ascii(vertices: list[list[float]], faces: list[list[int]]) -> str:
    rows = [" ".join(map(str, v)) for v in vertices]
    rows += [" ".join(map(str, [len(f), *f])) for f in faces]
    return (PLY_HEADER.format(fmt="ascii", vertices=len(vertices), faces=len(faces))
            + "\n".join(rows) + "\n")


def stl_binary(triangles: np.ndarray, announced: int | None = None) -> bytes:
    triangles = np.asarray(triangles, "<f4").reshape(-1, 3, 3)
    count = len(triangles) if announced is None else announced
    rows = b"".join(b"\0" * 12 + t.tobytes() + b"\0\0" for t in triangles)
    return b"binary stl".ljust(80, b"\0") + struct.pack("<I", count) + rows


STL_ASCII = ("solid box\n" + "".join(
    "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
    "endfacet\n" for _ in range(4)) + "endsolid box\n")
OFF = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n"


def gltf_document(positions: list[list[float]] = TRIANGLE, indices: tuple[int, ...] = (0, 1, 2),
                  mode: int = 4) -> tuple[dict, bytes]:
    """A minimal glTF 2.0 document (one primitive) and its binary buffer."""
    position_bytes = np.asarray(positions, "<f4").tobytes()
    index_bytes = np.asarray(indices, "<u4").tobytes()
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": mode}]}],
        "buffers": [{"byteLength": len(position_bytes) + len(index_bytes)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(position_bytes)},
            {"buffer": 0, "byteOffset": len(position_bytes), "byteLength": len(index_bytes)}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"}],
    }
    return document, position_bytes + index_bytes


def textured_glb(image: bytes) -> bytes:
    """A GLB whose triangle has UVs and a base-colour texture embedded as ``image``."""
    document, blob = gltf_document()
    uv_bytes = np.asarray([[0, 0], [1, 0], [0, 1]], "<f4").tobytes()
    views = document["bufferViews"]
    views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(uv_bytes)})
    document["accessors"].append({"bufferView": 2, "componentType": 5126, "count": 3,
                                  "type": "VEC2"})
    blob += uv_bytes
    views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(image)})
    blob += image
    document["buffers"][0]["byteLength"] = len(blob)
    document["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 2
    document["meshes"][0]["primitives"][0]["material"] = 0
    document["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    document["textures"] = [{"source": 0}]
    document["images"] = [{"bufferView": 3, "mimeType": "image/png"}]
    return glb(document, blob)


def glb(document: dict, blob: bytes, *, version: int = 2, total: int | None = None,
        json_length: int | None = None, json_bytes: bytes | None = None) -> bytes:
    text = json_bytes if json_bytes is not None else json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = (struct.pack("<II", len(text) if json_length is None else json_length, 0x4E4F534A)
            + text + struct.pack("<II", len(blob), 0x004E4942) + blob)
    return struct.pack("<III", 0x46546C67, version, 12 + len(body) if total is None else total) \
        + body


def good_glb() -> bytes:
    return glb(*gltf_document())


def gltf_with_buffer_uri(uri: str) -> str:
    document, _ = gltf_document()
    document["buffers"][0]["uri"] = uri
    return json.dumps(document)


def edited_glb(edit: Callable[[dict], None]) -> bytes:
    document, blob = gltf_document()
    edit(document)
    return glb(document, blob)


def _chunk(kind: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def png_header_only(width: int, height: int) -> bytes:
    """A PNG that claims ``width x height`` but holds no pixels: a decompression bomb's
    header, costing nothing to make. Refusing it by its size (rather than failing to decode
    it) shows the size was checked before decoding."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr) + _chunk(b"IDAT", zlib.compress(b""))
            + _chunk(b"IEND", b""))


def small_png() -> bytes:
    buffer = io.BytesIO()
    Image.new("RGB", (4, 4), (200, 30, 30)).save(buffer, format="PNG")
    return buffer.getvalue()


def session(**content: object) -> str:
    return json.dumps({"format": "celviewer-session", "version": 1, **content})


@dataclass(frozen=True)
class Fifo:
    """A named pipe in place of a file: opening it for reading would wait for a writer."""


@dataclass(frozen=True)
class Sparse:
    """A sparse file of ``size`` bytes that starts with ``head``: its stated size costs no
    disk, and reading it through would take as long as that size says."""

    size: int
    head: bytes = b""


@dataclass(frozen=True)
class Link:
    """A symbolic link to ``target`` (``/dev/zero``: a file that never ends)."""

    target: str


def glb_cut_in_binary_header() -> bytes:
    """A GLB whose length fields agree with the file, cut inside its binary chunk's header."""
    whole = good_glb()
    json_length = int.from_bytes(whole[12:16], "little")
    cut = whole[:20 + json_length + 3]
    return cut[:8] + struct.pack("<I", len(cut)) + cut[12:]


def glb_dataless_accessor(count: int) -> bytes:
    """A GLB whose POSITION accessor declares ``count`` elements and has no buffer view."""
    def edit(document: dict) -> None:
        document["accessors"][0] = {"componentType": 5126, "count": count, "type": "VEC3"}
    return edited_glb(edit)


def look(**content: object) -> str:
    return json.dumps({"format": "celviewer-look", "version": 1, **content})


# --- the corpus --------------------------------------------------------------------------------

Kind = Literal["mesh", "texture", "ramp", "session", "look"]
Files = dict[str, "bytes | str | Fifo | Sparse | Link"]


@dataclass(frozen=True)
class Case:
    id: str
    kind: Kind
    #: file name -> content; the first file is the one that is opened
    files: Files
    fragment: str
    outcome: Literal["error", "warning"] = "error"


def _files(name: str, content: bytes | str | Fifo | Sparse | Link,
           **others: bytes | str | Fifo | Sparse | Link) -> Files:
    return {name: content, **{key.replace("__", "/").replace("_dot_", "."): value
                              for key, value in others.items()}}


CORPUS: list[Case] = [
    # empty files of every format (an empty .obj is in test_mesh)
    Case("empty stl", "mesh", _files("empty.stl", b""), "empty"),
    Case("empty ply", "mesh", _files("empty.ply", b""), "empty"),
    Case("empty off", "mesh", _files("empty.off", b""), "empty"),
    Case("empty glb", "mesh", _files("empty.glb", b""), "empty"),
    Case("empty gltf", "mesh", _files("empty.gltf", b"  \n"), "empty"),
    # truncated files
    Case("truncated text stl", "mesh", _files("cut.stl", STL_ASCII[:150]), "endsolid"),
    Case("truncated binary stl", "mesh",
         _files("cut.stl", stl_binary(np.tile(TRIANGLE, (4, 1)))[:-30]), "4 triangles"),
    Case("truncated text ply", "mesh",
         _files("cut.ply", ply_ascii(TRIANGLE * 2, [[0, 1, 2], [3, 4, 5]])[:-8]),
         "only 7 lines follow"),
    Case("truncated binary ply faces", "mesh",
         _files("cut.ply", ply_binary(TRIANGLE * 2, [[0, 1, 2], [3, 4, 5]])[:-5]),
         "truncated or corrupt"),
    Case("truncated off", "mesh", _files("cut.off", OFF[:-9]), "only 5 of those 6 lines"),
    Case("truncated glb", "mesh", _files("cut.glb", good_glb()[:100]), "GLB header announces"),
    Case("truncated gltf", "mesh", _files("cut.gltf", gltf_with_buffer_uri("x.bin")[:60]),
         "not JSON (line 1"),
    # garbage
    Case("garbage stl", "mesh", _files("noise.stl", bytes(range(256)) * 3),
         "not a complete STL file"),
    Case("garbage gltf", "mesh", _files("noise.gltf", bytes(range(1, 256)) * 3),
         "not JSON (it is not text)"),
    Case("utf-16 obj", "mesh", _files("wide.obj", OBJ.encode("utf-16")), "UTF-16"),
    Case("latin-1 ply header", "mesh",
         _files("latin.ply", ply_ascii(TRIANGLE, [[0, 1, 2]]).replace(
             "end_header", "comment caf\xe9\nend_header").encode("latin-1")),
         "neither valid text"),
    # wrong extensions
    Case("png named obj", "mesh", _files("picture.obj", small_png()), "is a PNG image"),
    Case("obj named stl", "mesh", _files("model.stl", OBJ),
         "is an OBJ file, not an STL file; rename it to model.obj"),
    Case("ply named obj", "mesh", _files("scan.obj", ply_ascii(TRIANGLE, [[0, 1, 2]])),
         "is a PLY file, not an OBJ file"),
    Case("glb named gltf", "mesh", _files("model.gltf", good_glb()), "is a GLB file"),
    Case("binary stl named ply", "mesh", _files("part.ply", stl_binary(TRIANGLE)),
         "is an STL file, not a PLY file"),
    Case("session named obj", "mesh", _files("look.obj", session()),
         "is a celviewer session, not an OBJ file; open it as a session"),
    Case("zip named glb", "mesh", _files("archive.glb", b"PK\x03\x04" + b"\0" * 60),
         "is a ZIP archive"),
    # numbers that are not coordinates
    Case("nan in binary ply", "mesh",
         _files("nan.ply", ply_binary([[0, 0, 0], [1, float("nan"), 0], [0, 1, 0]],
                                      [[0, 1, 2]])), "NaN or infinite"),
    Case("inf in binary stl", "mesh",
         _files("inf.stl", stl_binary([[0, 0, 0], [float("inf"), 0, 0], [0, 1, 0]])),
         "NaN or infinite"),
    Case("nan in glb", "mesh",
         _files("nan.glb", glb(*gltf_document([[0, 0, 0], [1, float("nan"), 0], [0, 1, 0]]))),
         "NaN or infinite"),
    Case("nan node transform", "mesh",
         _files("node.glb", edited_glb(lambda d: d["nodes"][0].update(
             matrix=[float("nan")] * 16))), "transform is not finite"),
    Case("coordinates beyond float32", "mesh",
         _files("far.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1e39 0\nf 1 2 3\n"), "too large"),
    # faces
    Case("zero-area faces", "mesh",
         _files("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\n"),
         "all 2 of its faces have zero area"),
    Case("negative obj index out of range", "mesh",
         _files("neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n"), "out of range"),
    Case("negative ply index", "mesh",
         _files("neg.ply", ply_ascii(TRIANGLE, [[0, -1, 2]])), "vertex -1"),
    Case("glb index out of range", "mesh",
         _files("range.glb", glb(*gltf_document(indices=(0, 1, 7)))), "vertex 7"),
    Case("glb point cloud", "mesh", _files("points.glb", glb(*gltf_document(mode=0))),
         "point cloud"),
    Case("glb line set", "mesh",
         _files("lines.glb", glb(*gltf_document(indices=(0, 1, 1, 2), mode=1))), "line set"),
    Case("off point cloud", "mesh", _files("cloud.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"),
         "point cloud"),
    # GLB whose structure lies
    Case("glb broken json chunk", "mesh",
         _files("json.glb", glb({}, b"", json_bytes=b'{"asset": {"version": "2.0"}, "meshes": [')),
         "JSONDecodeError"),
    Case("glb json length lies", "mesh",
         _files("jsonlen.glb", glb(*gltf_document(), json_length=10**9)), "1.0 GB"),
    Case("glb total length lies", "mesh",
         _files("total.glb", glb(*gltf_document(), total=2**31)), "2.1 GB"),
    Case("glb accessor count lies", "mesh",
         _files("count.glb", edited_glb(lambda d: d["accessors"][0].update(count=10**9))),
         "truncated or corrupt"),
    Case("glb buffer view lies", "mesh",
         _files("view.glb", edited_glb(lambda d: d["bufferViews"][1].update(byteOffset=10**9))),
         "truncated or corrupt"),
    Case("glb version 1", "mesh", _files("old.glb", glb(*gltf_document(), version=1)),
         "version 1"),
    # files the user did not pick
    Case("gltf buffer in the parent folder", "mesh",
         _files("escape.gltf", gltf_with_buffer_uri("../secret.bin")),
         "refers to ../secret.bin, which is outside its folder"),
    Case("gltf buffer by absolute path", "mesh",
         _files("absolute.gltf", gltf_with_buffer_uri("{tmp}/secret.bin")),
         "secret.bin, which is outside its folder"),
    Case("gltf buffer as a file uri", "mesh",
         _files("uri.gltf", gltf_with_buffer_uri("file:///etc/passwd")),
         "refers to file:///etc/passwd, which was not found"),
    # headers that announce more than the file holds, refused before anything is allocated
    Case("binary ply announcing 10^12 faces", "mesh",
         _files("huge.ply", ply_binary(TRIANGLE, [[0, 1, 2]], announced=(3, 10**12))),
         "10^12 faces"),
    Case("text ply announcing 10^12 vertices", "mesh",
         _files("huge-text.ply", PLY_HEADER.format(fmt="ascii", vertices=10**12, faces=1)
                + "0 0 0\n"), "10^12 vertices"),
    Case("off announcing 10^12 faces", "mesh", _files("huge.off", "OFF\n3 1000000000000 0\n"),
         "10^12 faces"),
    Case("stl announcing 2^32-1 triangles", "mesh",
         _files("huge.stl", stl_binary(TRIANGLE, announced=2**32 - 1)), "4294967295 triangles"),
    Case("ply negative count", "mesh",
         _files("minus.ply", PLY_HEADER.format(fmt="ascii", vertices=-3, faces=1)), "negative"),
    # materials that name images that cannot be used: the mesh loads, without the texture
    Case("mtl names a missing image", "mesh",
         _files("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd nowhere.png\n"),
         "texture nowhere.png was not found", "warning"),
    Case("mtl names a corrupt image", "mesh",
         _files("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd broken.png\n",
                broken_dot_png=small_png()[:40]),
         "texture broken.png is not a readable image", "warning"),
    Case("mtl names a decompression bomb", "mesh",
         _files("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd bomb.png\n",
                bomb_dot_png=png_header_only(20000, 20000)),
         "bomb.png is far too large an image", "warning"),
    Case("mtl names an image larger than allowed", "mesh",
         _files("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd big.png\n", big_dot_png=png_header_only(9000, 9000)),
         "big.png is 9000x9000 pixels, larger than the 8192x8192", "warning"),
    Case("mtl names an image outside the folder", "mesh",
         _files("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd ../private/photo.png\n"),
         "texture ../private/photo.png is outside the mesh's folder", "warning"),
    Case("mtl outside the folder", "mesh",
         _files("skin.obj", "mtllib ../elsewhere/skin.mtl\nusemtl m\n" + OBJ_WITH_UVS),
         "material file ../elsewhere/skin.mtl is outside the mesh's folder", "warning"),
    Case("glb embeds an image larger than allowed", "mesh",
         _files("skin.glb", textured_glb(png_header_only(9000, 9000))),
         "its embedded texture is 9000x9000 pixels", "warning"),
    # --texture images
    Case("texture decompression bomb", "texture", _files("bomb.png", png_header_only(20000, 20000)),
         "far too large an image"),
    Case("texture larger than allowed", "texture", _files("big.png", png_header_only(9000, 9000)),
         "9000x9000 pixels"),
    Case("texture that is an obj", "texture", _files("skin.png", OBJ), "is not an image"),
    # ramps (test_ramp covers sizes, ranges and non-numbers)
    Case("ramp that is a session", "ramp", _files("look.json", session()),
         "not a celviewer ramp"),
    Case("ramp that is a mesh", "ramp", _files("model.txt", OBJ), "line 1 has 4 numbers"),
    # sessions: values of the right type that cannot be used
    Case("session ramp out of range", "session",
         _files("s.json", session(ramp={"texels": [[0.2, 0.2, 0.2], [1.5, 1, 1]]})),
         "ramp.texels are not usable: ramp texel 1 has value 1.5, outside 0..1"),
    Case("session ramp of one texel", "session",
         _files("s.json", session(ramp={"texels": [[0.5, 0.5, 0.5]]})), "1 texel"),
    Case("session field of view 0", "session", _files("s.json", session(camera={"fov": 0})),
         "camera.fov must be between 1 and 179 degrees"),
    Case("session export size 0x0", "session",
         _files("s.json", session(export={"size": [0, 0]})), "export.size"),
    Case("session msaa 3", "session", _files("s.json", session(view={"msaa": 3})),
         "view.msaa must be 0, 2 or 4"),
    Case("session colour out of range", "session",
         _files("s.json", session(view={"background": [5, 0, 0, 1]})),
         "view.background must have components in 0..1"),
    Case("session camera at the target", "session",
         _files("s.json", session(camera={"distance": 0})), "camera.distance"),
    Case("session version 0", "session", _files("s.json", session().replace('"version": 1',
                                                                             '"version": 0')),
         "unknown session version 0"),
    Case("session nested too deeply", "session",
         _files("s.json", '{"format": "celviewer-session", "camera": ' + "[" * 100_000),
         "nested too deeply"),
    Case("session with a huge number", "session",
         _files("s.json", '{"format": "celviewer-session", "version": 1, "camera": {"fov": '
                + "9" * 5000 + "}}"), "number is too long"),
    Case("session path with a NUL", "session",
         _files("s.json", session(mesh={"path": "model\u0000.obj"})), "NUL"),
    Case("session that is a ramp", "session",
         _files("s.json", '{"format": "celviewer-ramp", "version": 1, "texels": [0, 1]}'),
         "not a celviewer session"),
    # --- files that never end: only regular files are opened, nothing is read unbounded
    Case("fifo as mesh", "mesh", _files("pipe.obj", Fifo()), "is a named pipe (FIFO)"),
    Case("fifo as texture", "texture", _files("pipe.png", Fifo()), "is a named pipe (FIFO)"),
    Case("fifo as ramp", "ramp", _files("pipe.txt", Fifo()), "is a named pipe (FIFO)"),
    Case("fifo as session", "session", _files("pipe.json", Fifo()), "is a named pipe (FIFO)"),
    Case("fifo as gradient", "ramp", _files("pipe.ggr", Fifo()), "is a named pipe (FIFO)"),
    Case("gradient linked to /dev/zero", "ramp", _files("zero.ggr", Link("/dev/zero")),
         "is a character device"),
    Case("fifo as mtl", "mesh",
         _files("skin.obj", "mtllib pipe.mtl\nusemtl m\n" + OBJ_WITH_UVS, pipe_dot_mtl=Fifo()),
         "material file pipe.mtl is a named pipe (FIFO)", "warning"),
    Case("fifo as an mtl's texture", "mesh",
         _files("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd pipe.png\n", pipe_dot_png=Fifo()),
         "texture pipe.png is a named pipe (FIFO)", "warning"),
    Case("fifo as gltf buffer", "mesh",
         _files("piped.gltf", gltf_with_buffer_uri("pipe.bin"), pipe_dot_bin=Fifo()),
         "refers to pipe.bin, which is a named pipe (FIFO)"),
    Case("sparse terabyte text ply", "mesh",
         _files("vast.ply", Sparse(10**12, ply_ascii(TRIANGLE, [[0, 1, 2]]).encode())),
         "sparse file"),
    Case("sparse terabyte off", "mesh",
         _files("vast.off", Sparse(10**12, OFF.encode())), "sparse file"),
    Case("sparse terabyte off announcing much", "mesh",
         _files("vast2.off", Sparse(10**12, b"OFF\n100000000 100000000 0\n")), "sparse file"),
    # --- memory: sizes checked against what the format can need, before reading
    Case("sparse 8 GB mtl", "mesh",
         _files("skin.obj", "mtllib big.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                big_dot_mtl=Sparse(8 << 30, b"newmtl m\n")),
         "material file big.mtl is 8 GB, far too large", "warning"),
    Case("sparse 8 GB texture of an mtl", "mesh",
         _files("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd big.png\n",
                big_dot_png=Sparse(8 << 30, small_png())),
         "texture big.png is 8 GB, far too large", "warning"),
    Case("sparse 8 GB texture", "texture", _files("big.png", Sparse(8 << 30, small_png())),
         "larger than any texture celviewer accepts could need"),
    Case("ramp linked to /dev/zero", "ramp", _files("zero.txt", Link("/dev/zero")),
         "is a character device"),
    Case("session linked to /dev/zero", "session", _files("zero.json", Link("/dev/zero")),
         "is a character device"),
    Case("glb accessor of 10^9 elements without data", "mesh",
         _files("dataless.glb", glb_dataless_accessor(10**9)), "10^9 elements"),
    Case("ramp image 256 x 600000", "ramp", _files("tall.png", png_header_only(256, 600_000)),
         "256x600000 pixels, far more than a ramp"),
    # --- the sentence names the real problem
    Case("obj index 0", "mesh",
         _files("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 0 1 2\nf 1 2 3\n"),
         "line 5 uses vertex index 0, an invalid OBJ index"),
    Case("obj texture index 0", "mesh",
         _files("zero.obj", OBJ_WITH_UVS.replace("f 1/1 2/2", "f 1/0 2/2")),
         "texture coordinate index 0"),
    Case("glb cut in its binary chunk header", "mesh",
         _files("cut.glb", glb_cut_in_binary_header()), "is truncated; the header of its binary"),
    Case("glb scene naming a missing node", "mesh",
         _files("scene.glb", edited_glb(lambda d: d["scenes"][0].update(nodes=[0, 4]))),
         "scene 0 refers to node 4, which does not exist (it has 1 node)"),
    Case("glb node naming a missing mesh", "mesh",
         _files("node.glb", edited_glb(lambda d: d["nodes"][0].update(mesh=3))),
         "node 0 refers to mesh 3, which does not exist"),
    Case("glb buffer longer than its binary chunk", "mesh",
         _files("short.glb", edited_glb(lambda d: d["buffers"][0].update(byteLength=4096))),
         "its buffer 0 declares 4.1 kB, but its binary chunk holds 48 bytes"),
    Case("session with an empty mesh path", "session",
         _files("empty-path.json", session(mesh={"path": ""})), "mesh.path is empty"),
    Case("session integer beyond a float", "session",
         _files("s.json", session(view={"msaa": 10**400})), "view.msaa must be 0, 2 or 4"),
    Case("session float field given a huge integer", "session",
         _files("s.json", session(camera={"fov": 10**400})), "camera.fov must be a finite"),
    # --- silence: what is read differently from what the file says gets a sentence
    Case("obj relative index pointing forward", "mesh",
         _files("forward.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n"),
         "line 3 uses a relative (negative) index that reaches back past the first vertex",
         "warning"),
    Case("binary stl with a trailing byte", "mesh",
         _files("padded.stl", stl_binary(np.tile(TRIANGLE, (2, 1))) + b"\n"),
         "has 1 byte after its last triangle, which were ignored", "warning"),
    # look files: each refused with one sentence naming the file
    Case("look that is a session", "look", _files("l.json", session()),
         "l.json: is not a celviewer look"),
    Case("look from a newer celviewer", "look",
         _files("l.json", look().replace('"version": 1', '"version": 7')), "newer celviewer"),
    Case("look with a bad shade colour", "look",
         _files("l.json", look(shading={"shade_color": [2, 0, 0, 1]})),
         "l.json: shading.shade_color must have components in 0..1"),
    Case("look with the mesh in it", "look", _files("l.json", look(mesh={"path": "a.obj"})),
         "l.json: has unknown key 'mesh'"),
    Case("look with a light's position", "look",
         _files("l.json", look(lights=[{"vector": [0, 0, 1]}])),
         "lights[0] has unknown key 'vector'"),
    Case("look with a negative rim", "look", _files("l.json", look(rim={"width": -1})),
         "rim.width must be between 0 and 1"),
    Case("look with a text intensity", "look",
         _files("l.json", look(lights=[{"intensity": "bright"}])),
         "lights[0].intensity must be a finite number"),
    Case("look that is not JSON", "look", _files("l.json", "{not json"), "not valid JSON"),
]


def test_the_corpus_is_large_and_distinct() -> None:
    assert len(CORPUS) >= 30
    assert len({case.id for case in CORPUS}) == len(CORPUS)


def _make(case: Case, folder: Path) -> Path:
    (folder / "secret.bin").write_bytes(b"\0" * 48)  # what the escaping glTF files point at
    inside = folder / "model"
    inside.mkdir()
    for name, content in case.files.items():
        path = inside / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, Fifo):
            os.mkfifo(path)
        elif isinstance(content, Sparse):
            with path.open("wb") as handle:
                handle.write(content.head)
                handle.truncate(content.size)
        elif isinstance(content, Link):
            path.symlink_to(content.target)
        elif isinstance(content, str):
            path.write_bytes(content.replace("{tmp}", str(folder)).encode("utf-8"))
        else:
            path.write_bytes(content)
    return inside / next(iter(case.files))


def _quad(folder: Path) -> Path:
    path = folder / "quad.obj"
    path.write_text(OBJ_WITH_UVS)
    return path


def _open(case: Case, path: Path) -> list[str]:
    """Open ``path`` the way the case says; returns the warnings."""
    if case.kind == "mesh":
        return load_mesh(path).source.warnings
    if case.kind == "texture":
        return read_mesh(_quad(path.parent), texture=path).warnings
    if case.kind == "ramp" and path.suffix == ".ggr":
        from celviewer.core.shading.ggr import load_ggr

        load_ggr(path)
    elif case.kind == "ramp":
        load_ramp(path)
    elif case.kind == "look":
        load_look(path)
    else:
        load_session(path)
    return []


def _argv(case: Case, path: Path, out: Path) -> list[str]:
    quad = str(_quad(path.parent)) if case.kind != "mesh" else ""
    common = ["-o", str(out), "--size", "32x24", "--msaa", "0"]
    return {"mesh": ["render", str(path), *common],
            "texture": ["render", quad, "--texture", str(path), *common],
            "ramp": ["render", quad, "--ramp", str(path), *common],
            "session": ["render", "--session", str(path), *common],
            "look": ["render", quad, "--look", str(path), *common]}[case.kind]


def _check_sentence(message: str, name: str, fragment: str) -> None:
    assert message.startswith(f"{name}: "), message
    assert fragment in message, message
    assert message.endswith(".") and "\n" not in message, message
    assert "Traceback" not in message


@pytest.mark.parametrize("case", CORPUS, ids=[case.id for case in CORPUS])
def test_hostile_input_gives_one_sentence(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                          case: Case) -> None:
    path = _make(case, tmp_path)
    # the sentence names the file the user opened (a texture's or ramp's own name)
    if case.outcome == "error":
        with pytest.raises(CelviewerError) as caught:
            _open(case, path)
        _check_sentence(str(caught.value), path.name, case.fragment)
    else:
        warnings = _open(case, path)
        assert len(warnings) == 1, warnings
        _check_sentence(warnings[0], path.name, case.fragment)

    out = tmp_path / "out.png"
    code = main(_argv(case, path, out))
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"celviewer: {path.name}: ") and case.fragment in lines[0], err
    if case.outcome == "error":
        assert code == 2 and not out.exists()
    else:
        assert code == 0 and out.exists()


def test_every_case_stays_within_3_gb_and_30_s(tmp_path: Path) -> None:
    """Every case again through ``celviewer render``, in a child process whose address space
    is capped at 3 GB, each case under a 30 s alarm: a case that allocates past the cap or
    hangs gives another sentence (or none) and fails here."""
    commands, expected = [], []
    for number, case in enumerate(CORPUS):
        folder = tmp_path / f"case{number}"
        folder.mkdir()
        path = _make(case, folder)
        commands.append(_argv(case, path, folder / "out.png"))
        expected.append((case, path, folder / "out.png"))
    outcomes = run_bounded(commands)
    for (case, path, out), outcome in zip(expected, outcomes, strict=True):
        lines = outcome.stderr.strip().splitlines()
        assert outcome.seconds < SECONDS_LIMIT, (case.id, outcome)
        assert len(lines) == 1 and case.fragment in lines[0], (case.id, outcome)
        assert lines[0].startswith(f"celviewer: {path.name}: "), (case.id, outcome)
        assert outcome.code == (2 if case.outcome == "error" else 0), (case.id, outcome)
        assert out.exists() == (case.outcome == "warning"), case.id


# --- large input: refused from the header or the file size, before it is read -----------------


@pytest.fixture
def no_parsing(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail if trimesh is asked to parse anything: the refusal must come first."""
    import trimesh

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the file was handed to trimesh")

    monkeypatch.setattr(trimesh, "load_scene", refuse)


def test_a_mesh_larger_than_memory_is_refused_before_it_is_read(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, no_parsing: None) -> None:
    # a binary PLY that really holds 10^8 faces by its size (a sparse file: no disk used)
    path = tmp_path / "scan.ply"
    header = ply_binary([], [], announced=(3, 10**8))
    with path.open("wb") as handle:
        handle.write(header)
        handle.truncate(len(header) + 36 + 13 * 10**8)
    monkeypatch.setattr(preflight, "available_memory", lambda: 4 * 10**9)
    with pytest.raises(MeshLoadError) as caught:
        read_mesh(path)
    message = str(caught.value)
    assert message.startswith("scan.ply: is too large for the memory available"), message
    assert "1.3 GB file needs about 27.3 GB" in message and "4.0 GB is free" in message


@pytest.mark.parametrize("suffix", [".obj", ".glb", ".stl", ".off"])
def test_memory_check_applies_to_every_format(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              no_parsing: None, suffix: str) -> None:
    content = {".obj": OBJ.encode(), ".glb": good_glb(), ".stl": stl_binary(TRIANGLE),
               ".off": OFF.encode()}[suffix]
    path = tmp_path / f"model{suffix}"
    path.write_bytes(content)
    monkeypatch.setattr(preflight, "available_memory", lambda: 100)
    with pytest.raises(MeshLoadError, match=rf"^model\{suffix}: is too large for the memory"):
        read_mesh(path)


def test_available_memory_is_known_here() -> None:
    room = preflight.available_memory()
    assert room is not None and room > 10**8


@pytest.mark.parametrize("make", [
    lambda: ply_binary(TRIANGLE, [[0, 1, 2]], announced=(3, 10**12)),
    lambda: stl_binary(TRIANGLE, announced=2**32 - 1),
    lambda: glb(*gltf_document(), json_length=2**32 - 1),
], ids=["ply", "stl", "glb"])
def test_headers_claiming_huge_counts_are_refused_without_parsing(
        tmp_path: Path, no_parsing: None, make: Callable[[], bytes]) -> None:
    path = tmp_path / ("huge" + {b"ply": ".ply", b"bin": ".stl", b"glT": ".glb"}[make()[:3]])
    path.write_bytes(make())
    with pytest.raises(MeshLoadError, match=r"announces"):
        read_mesh(path)
