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

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from bounded import SECONDS_LIMIT, run_bounded
from hostilefixtures import (
    OBJ,
    OBJ_WITH_UVS,
    OFF,
    PLY_HEADER,
    STL_ASCII,
    TRIANGLE,
    Case,
    Fifo,
    Link,
    Sparse,
    edited_glb,
    given,
    glb,
    glb_cut_in_binary_header,
    glb_dataless_accessor,
    gltf_document,
    gltf_with_buffer_uri,
    good_glb,
    look,
    ply_ascii,
    ply_binary,
    png_header_only,
    session,
    small_png,
    stl_binary,
    textured_glb,
    textured_gltf,
)

from celviewer.cli import main
from celviewer.core.errors import CelviewerError, MeshLoadError
from celviewer.core.io import load_mesh, preflight, read_mesh
from celviewer.core.shading.ramp import load_ramp
from celviewer.look import load_look
from celviewer.session import load_session

CORPUS: list[Case] = [
    # empty files of every format (an empty .obj is in test_mesh)
    Case("empty stl", "mesh", given("empty.stl", b""), "empty"),
    Case("empty ply", "mesh", given("empty.ply", b""), "empty"),
    Case("empty off", "mesh", given("empty.off", b""), "empty"),
    Case("empty glb", "mesh", given("empty.glb", b""), "empty"),
    Case("empty gltf", "mesh", given("empty.gltf", b"  \n"), "empty"),
    # truncated files
    Case("truncated text stl", "mesh", given("cut.stl", STL_ASCII[:150]), "endsolid"),
    Case("truncated binary stl", "mesh",
         given("cut.stl", stl_binary(np.tile(TRIANGLE, (4, 1)))[:-30]), "4 triangles"),
    Case("truncated text ply", "mesh",
         given("cut.ply", ply_ascii(TRIANGLE * 2, [[0, 1, 2], [3, 4, 5]])[:-8]),
         "only 7 lines follow"),
    Case("truncated binary ply faces", "mesh",
         given("cut.ply", ply_binary(TRIANGLE * 2, [[0, 1, 2], [3, 4, 5]])[:-5]),
         "truncated or corrupt"),
    Case("truncated off", "mesh", given("cut.off", OFF[:-9]), "only 5 of those 6 lines"),
    Case("truncated glb", "mesh", given("cut.glb", good_glb()[:100]), "GLB header announces"),
    Case("truncated gltf", "mesh", given("cut.gltf", gltf_with_buffer_uri("x.bin")[:60]),
         "not JSON (line 1"),
    # garbage
    Case("garbage stl", "mesh", given("noise.stl", bytes(range(256)) * 3),
         "not a complete STL file"),
    Case("garbage gltf", "mesh", given("noise.gltf", bytes(range(1, 256)) * 3),
         "not JSON (it is not text)"),
    Case("utf-16 obj", "mesh", given("wide.obj", OBJ.encode("utf-16")), "UTF-16"),
    Case("latin-1 ply header", "mesh",
         given("latin.ply", ply_ascii(TRIANGLE, [[0, 1, 2]]).replace(
             "end_header", "comment caf\xe9\nend_header").encode("latin-1")),
         "neither valid text"),
    # wrong extensions
    Case("png named obj", "mesh", given("picture.obj", small_png()), "is a PNG image"),
    Case("obj named stl", "mesh", given("model.stl", OBJ),
         "is an OBJ file, not an STL file; rename it to model.obj"),
    Case("ply named obj", "mesh", given("scan.obj", ply_ascii(TRIANGLE, [[0, 1, 2]])),
         "is a PLY file, not an OBJ file"),
    Case("glb named gltf", "mesh", given("model.gltf", good_glb()), "is a GLB file"),
    Case("binary stl named ply", "mesh", given("part.ply", stl_binary(TRIANGLE)),
         "is an STL file, not a PLY file"),
    Case("session named obj", "mesh", given("look.obj", session()),
         "is a celviewer session, not an OBJ file; open it as a session"),
    Case("zip named glb", "mesh", given("archive.glb", b"PK\x03\x04" + b"\0" * 60),
         "is a ZIP archive"),
    # numbers that are not coordinates
    Case("nan in binary ply", "mesh",
         given("nan.ply", ply_binary([[0, 0, 0], [1, float("nan"), 0], [0, 1, 0]],
                                      [[0, 1, 2]])), "NaN or infinite"),
    Case("inf in binary stl", "mesh",
         given("inf.stl", stl_binary([[0, 0, 0], [float("inf"), 0, 0], [0, 1, 0]])),
         "NaN or infinite"),
    Case("nan in glb", "mesh",
         given("nan.glb", glb(*gltf_document([[0, 0, 0], [1, float("nan"), 0], [0, 1, 0]]))),
         "NaN or infinite"),
    Case("nan node transform", "mesh",
         given("node.glb", edited_glb(lambda d: d["nodes"][0].update(
             matrix=[float("nan")] * 16))), "transform is not finite"),
    Case("coordinates beyond float32", "mesh",
         given("far.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1e39 0\nf 1 2 3\n"), "too large"),
    # faces
    Case("zero-area faces", "mesh",
         given("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\n"),
         "all 2 of its faces have zero area"),
    Case("negative obj index out of range", "mesh",
         given("neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n"), "out of range"),
    Case("negative ply index", "mesh",
         given("neg.ply", ply_ascii(TRIANGLE, [[0, -1, 2]])), "vertex -1"),
    Case("glb index out of range", "mesh",
         given("range.glb", glb(*gltf_document(indices=(0, 1, 7)))), "vertex 7"),
    Case("glb point cloud", "mesh", given("points.glb", glb(*gltf_document(mode=0))),
         "point cloud"),
    Case("glb line set", "mesh",
         given("lines.glb", glb(*gltf_document(indices=(0, 1, 1, 2), mode=1))), "line set"),
    Case("off point cloud", "mesh", given("cloud.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"),
         "point cloud"),
    # GLB whose structure lies
    Case("glb broken json chunk", "mesh",
         given("json.glb", glb({}, b"", json_bytes=b'{"asset": {"version": "2.0"}, "meshes": [')),
         "JSONDecodeError"),
    Case("glb json length lies", "mesh",
         given("jsonlen.glb", glb(*gltf_document(), json_length=10**9)), "1.0 GB"),
    Case("glb total length lies", "mesh",
         given("total.glb", glb(*gltf_document(), total=2**31)), "2.1 GB"),
    Case("glb accessor count lies", "mesh",
         given("count.glb", edited_glb(lambda d: d["accessors"][0].update(count=10**9))),
         "truncated or corrupt"),
    Case("glb buffer view lies", "mesh",
         given("view.glb", edited_glb(lambda d: d["bufferViews"][1].update(byteOffset=10**9))),
         "truncated or corrupt"),
    Case("glb version 1", "mesh", given("old.glb", glb(*gltf_document(), version=1)),
         "version 1"),
    # files the user did not pick
    Case("gltf buffer in the parent folder", "mesh",
         given("escape.gltf", gltf_with_buffer_uri("../secret.bin")),
         "refers to ../secret.bin, which is outside its folder"),
    Case("gltf buffer by absolute path", "mesh",
         given("absolute.gltf", gltf_with_buffer_uri("{tmp}/secret.bin")),
         "secret.bin, which is outside its folder"),
    Case("gltf buffer as a file uri", "mesh",
         given("uri.gltf", gltf_with_buffer_uri("file:///etc/passwd")),
         "refers to file:///etc/passwd, which was not found"),
    # headers that announce more than the file holds, refused before anything is allocated
    Case("binary ply announcing 10^12 faces", "mesh",
         given("huge.ply", ply_binary(TRIANGLE, [[0, 1, 2]], announced=(3, 10**12))),
         "10^12 faces"),
    Case("text ply announcing 10^12 vertices", "mesh",
         given("huge-text.ply", PLY_HEADER.format(fmt="ascii", vertices=10**12, faces=1)
                + "0 0 0\n"), "10^12 vertices"),
    Case("off announcing 10^12 faces", "mesh", given("huge.off", "OFF\n3 1000000000000 0\n"),
         "10^12 faces"),
    Case("stl announcing 2^32-1 triangles", "mesh",
         given("huge.stl", stl_binary(TRIANGLE, announced=2**32 - 1)), "4294967295 triangles"),
    Case("ply negative count", "mesh",
         given("minus.ply", PLY_HEADER.format(fmt="ascii", vertices=-3, faces=1)), "negative"),
    # materials that name images that cannot be used: the mesh loads, without the texture
    Case("mtl names a missing image", "mesh",
         given("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd nowhere.png\n"),
         "texture nowhere.png was not found", "warning"),
    Case("mtl names a corrupt image", "mesh",
         given("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd broken.png\n",
                broken_dot_png=small_png()[:40]),
         "texture broken.png is not a readable image", "warning"),
    Case("mtl names a decompression bomb", "mesh",
         given("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd bomb.png\n",
                bomb_dot_png=png_header_only(20000, 20000)),
         "bomb.png is far too large an image", "warning"),
    Case("mtl names an image larger than allowed", "mesh",
         given("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd big.png\n", big_dot_png=png_header_only(9000, 9000)),
         "big.png is 9000x9000 pixels, larger than the 8192x8192", "warning"),
    Case("mtl names an image outside the folder", "mesh",
         given("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd ../private/photo.png\n"),
         "texture ../private/photo.png is outside the mesh's folder", "warning"),
    Case("mtl outside the folder", "mesh",
         given("skin.obj", "mtllib ../elsewhere/skin.mtl\nusemtl m\n" + OBJ_WITH_UVS),
         "material file ../elsewhere/skin.mtl is outside the mesh's folder", "warning"),
    Case("glb embeds an image larger than allowed", "mesh",
         given("skin.glb", textured_glb(png_header_only(9000, 9000))),
         "its embedded texture is 9000x9000 pixels", "warning"),
    # --texture images
    Case("texture decompression bomb", "texture", given("bomb.png", png_header_only(20000, 20000)),
         "far too large an image"),
    Case("texture larger than allowed", "texture", given("big.png", png_header_only(9000, 9000)),
         "9000x9000 pixels"),
    Case("texture that is an obj", "texture", given("skin.png", OBJ), "is not an image"),
    # ramps (test_ramp covers sizes, ranges and non-numbers)
    Case("ramp that is a session", "ramp", given("look.json", session()),
         "not a celviewer ramp"),
    Case("ramp that is a mesh", "ramp", given("model.txt", OBJ), "line 1 has 4 numbers"),
    # sessions: values of the right type that cannot be used
    Case("session ramp out of range", "session",
         given("s.json", session(ramp={"texels": [[0.2, 0.2, 0.2], [1.5, 1, 1]]})),
         "ramp.texels are not usable: ramp texel 1 has value 1.5, outside 0..1"),
    Case("session ramp of one texel", "session",
         given("s.json", session(ramp={"texels": [[0.5, 0.5, 0.5]]})), "1 texel"),
    Case("session field of view 0", "session", given("s.json", session(camera={"fov": 0})),
         "camera.fov must be between 1 and 179 degrees"),
    Case("session export size 0x0", "session",
         given("s.json", session(export={"size": [0, 0]})), "export.size"),
    Case("session msaa 3", "session", given("s.json", session(view={"msaa": 3})),
         "view.msaa must be 0, 2 or 4"),
    Case("session colour out of range", "session",
         given("s.json", session(view={"background": [5, 0, 0, 1]})),
         "view.background must have components in 0..1"),
    Case("session camera at the target", "session",
         given("s.json", session(camera={"distance": 0})), "camera.distance"),
    Case("session version 0", "session", given("s.json", session().replace('"version": 1',
                                                                             '"version": 0')),
         "unknown session version 0"),
    Case("session nested too deeply", "session",
         given("s.json", '{"format": "celviewer-session", "camera": ' + "[" * 100_000),
         "nested too deeply"),
    Case("session with a huge number", "session",
         given("s.json", '{"format": "celviewer-session", "version": 1, "camera": {"fov": '
                + "9" * 5000 + "}}"), "number is too long"),
    Case("session path with a NUL", "session",
         given("s.json", session(mesh={"path": "model\u0000.obj"})), "NUL"),
    Case("session that is a ramp", "session",
         given("s.json", '{"format": "celviewer-ramp", "version": 1, "texels": [0, 1]}'),
         "not a celviewer session"),
    # --- files that never end: only regular files are opened, nothing is read unbounded
    Case("fifo as mesh", "mesh", given("pipe.obj", Fifo()), "is a named pipe (FIFO)"),
    Case("fifo as texture", "texture", given("pipe.png", Fifo()), "is a named pipe (FIFO)"),
    Case("fifo as ramp", "ramp", given("pipe.txt", Fifo()), "is a named pipe (FIFO)"),
    Case("fifo as session", "session", given("pipe.json", Fifo()), "is a named pipe (FIFO)"),
    Case("fifo as gradient", "ramp", given("pipe.ggr", Fifo()), "is a named pipe (FIFO)"),
    Case("gradient linked to /dev/zero", "ramp", given("zero.ggr", Link("/dev/zero")),
         "is a character device"),
    Case("fifo as mtl", "mesh",
         given("skin.obj", "mtllib pipe.mtl\nusemtl m\n" + OBJ_WITH_UVS, pipe_dot_mtl=Fifo()),
         "material file pipe.mtl is a named pipe (FIFO)", "warning"),
    Case("fifo as an mtl's texture", "mesh",
         given("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd pipe.png\n", pipe_dot_png=Fifo()),
         "texture pipe.png is a named pipe (FIFO)", "warning"),
    Case("fifo as gltf buffer", "mesh",
         given("piped.gltf", gltf_with_buffer_uri("pipe.bin"), pipe_dot_bin=Fifo()),
         "refers to pipe.bin, which is a named pipe (FIFO)"),
    Case("sparse terabyte text ply", "mesh",
         given("vast.ply", Sparse(10**12, ply_ascii(TRIANGLE, [[0, 1, 2]]).encode())),
         "sparse file"),
    Case("sparse terabyte off", "mesh",
         given("vast.off", Sparse(10**12, OFF.encode())), "sparse file"),
    Case("sparse terabyte off announcing much", "mesh",
         given("vast2.off", Sparse(10**12, b"OFF\n100000000 100000000 0\n")), "sparse file"),
    # --- memory: sizes checked against what the format can need, before reading
    Case("sparse 8 GB mtl", "mesh",
         given("skin.obj", "mtllib big.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                big_dot_mtl=Sparse(8 << 30, b"newmtl m\n")),
         "material file big.mtl is 8 GB, far too large", "warning"),
    Case("sparse 8 GB texture of an mtl", "mesh",
         given("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
                skin_dot_mtl="newmtl m\nmap_Kd big.png\n",
                big_dot_png=Sparse(8 << 30, small_png())),
         "texture big.png is 8 GB, far too large", "warning"),
    Case("sparse 8 GB texture", "texture", given("big.png", Sparse(8 << 30, small_png())),
         "larger than any texture celviewer accepts could need"),
    Case("ramp linked to /dev/zero", "ramp", given("zero.txt", Link("/dev/zero")),
         "is a character device"),
    Case("session linked to /dev/zero", "session", given("zero.json", Link("/dev/zero")),
         "is a character device"),
    Case("glb accessor of 10^9 elements without data", "mesh",
         given("dataless.glb", glb_dataless_accessor(10**9)), "10^9 elements"),
    Case("ramp image 256 x 600000", "ramp", given("tall.png", png_header_only(256, 600_000)),
         "256x600000 pixels, far more than a ramp"),
    # --- the sentence names the real problem
    Case("obj index 0", "mesh",
         given("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 0 1 2\nf 1 2 3\n"),
         "line 5 uses vertex index 0, an invalid OBJ index"),
    Case("obj texture index 0", "mesh",
         given("zero.obj", OBJ_WITH_UVS.replace("f 1/1 2/2", "f 1/0 2/2")),
         "texture coordinate index 0"),
    Case("glb cut in its binary chunk header", "mesh",
         given("cut.glb", glb_cut_in_binary_header()), "is truncated; the header of its binary"),
    Case("glb scene naming a missing node", "mesh",
         given("scene.glb", edited_glb(lambda d: d["scenes"][0].update(nodes=[0, 4]))),
         "scene 0 refers to node 4, which does not exist (it has 1 node)"),
    Case("glb node naming a missing mesh", "mesh",
         given("node.glb", edited_glb(lambda d: d["nodes"][0].update(mesh=3))),
         "node 0 refers to mesh 3, which does not exist"),
    Case("glb buffer longer than its binary chunk", "mesh",
         given("short.glb", edited_glb(lambda d: d["buffers"][0].update(byteLength=4096))),
         "its buffer 0 declares 4.1 kB, but its binary chunk holds 48 bytes"),
    Case("session with an empty mesh path", "session",
         given("empty-path.json", session(mesh={"path": ""})), "mesh.path is empty"),
    Case("session integer beyond a float", "session",
         given("s.json", session(view={"msaa": 10**400})), "view.msaa must be 0, 2 or 4"),
    Case("session float field given a huge integer", "session",
         given("s.json", session(camera={"fov": 10**400})), "camera.fov must be a finite"),
    # --- silence: what is read differently from what the file says gets a sentence
    Case("obj relative index pointing forward", "mesh",
         given("forward.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n"),
         "line 3 uses a relative (negative) index that reaches back past the first vertex",
         "warning"),
    Case("binary stl with a trailing byte", "mesh",
         given("padded.stl", stl_binary(np.tile(TRIANGLE, (2, 1))) + b"\n"),
         "has 1 byte after its last triangle, which were ignored", "warning"),
    # --- symbolic links that loop, wherever a path is followed
    Case("mesh that is a loop of links", "mesh",
         given("loop.obj", Link("round.obj"), round_dot_obj=Link("loop.obj")),
         "is a loop of symbolic links (loop.obj -> round.obj -> loop.obj)"),
    Case("mtl that is a loop of links", "mesh",
         given("skin.obj", "mtllib loop.mtl\nusemtl m\n" + OBJ_WITH_UVS,
               loop_dot_mtl=Link("loop.mtl")),
         "its material file loop.mtl is a loop of symbolic links (loop.mtl -> loop.mtl)"),
    Case("mtl texture in a folder that loops", "mesh",
         given("skin.obj", "mtllib skin.mtl\nusemtl m\n" + OBJ_WITH_UVS,
               skin_dot_mtl="newmtl m\nmap_Kd maps/skin.png\n", maps=Link("maps")),
         "its texture maps/skin.png cannot be read, because its folder maps is a loop"),
    Case("gltf buffer that is a loop of links", "mesh",
         given("loop.gltf", gltf_with_buffer_uri("data.bin"), data_dot_bin=Link("more.bin"),
               more_dot_bin=Link("data.bin")),
         "its buffer data.bin is a loop of symbolic links (data.bin -> more.bin -> data.bin)"),
    Case("gltf image that is a loop of links", "mesh",
         given("loop.gltf", textured_gltf(uri="skin.png"), skin_dot_png=Link("skin.png")),
         "its texture skin.png is a loop of symbolic links"),
    Case("texture that is a loop of links", "texture", given("skin.png", Link("skin.png")),
         "is a loop of symbolic links (skin.png -> skin.png)"),
    Case("ramp that is a loop of links", "ramp", given("ramp.txt", Link("ramp.txt")),
         "is a loop of symbolic links"),
    Case("gradient that is a loop of links", "ramp", given("ramp.ggr", Link("ramp.ggr")),
         "is a loop of symbolic links"),
    Case("session that is a loop of links", "session", given("s.json", Link("s.json")),
         "is a loop of symbolic links"),
    # --- the glTF rules
    Case("glb requiring draco", "mesh", given("draco.glb", edited_glb(lambda d: d.update(
        extensionsUsed=["KHR_draco_mesh_compression"],
        extensionsRequired=["KHR_draco_mesh_compression"]))),
         "requires the glTF extension KHR_draco_mesh_compression (Draco-compressed geometry)"),
    Case("gltf requiring meshopt and an unknown extension", "mesh", given(
        "packed.gltf", textured_gltf(uri="skin.png").replace(
            '"asset"', '"extensionsRequired": ["EXT_meshopt_compression", "VENDOR_thing"], '
            '"asset"')),
         "requires the glTF extensions EXT_meshopt_compression (meshoptimizer-compressed "
         "buffers) and VENDOR_thing, which celviewer does not read"),
    Case("glb primitive naming a missing material", "mesh",
         given("mat.glb", edited_glb(lambda d: d["meshes"][0]["primitives"][0].update(
             material=2))), "mesh 0 refers to material 2, which does not exist (it has 0"),
    Case("glb texture that is not an image", "mesh",
         given("skin.glb", textured_glb(b"these bytes are no picture at all")),
         "the texture image 0 of material material0 is not an image", "warning"),
    Case("glb texture that is a decompression bomb", "mesh",
         given("skin.glb", textured_glb(png_header_only(20000, 20000))),
         "the texture image 0 of material material0 declares far more pixels", "warning"),
    Case("glb texture in ktx2", "mesh",
         given("skin.glb", textured_glb(b"\xabKTX 20\xbb\r\n\x1a\n" + b"\0" * 64,
                                         "image/ktx2")),
         "the texture image 0 of material material0 is a KTX2 (Basis Universal) texture",
         "warning"),
    Case("gltf texture as a data uri with broken base64", "mesh",
         given("skin.gltf", textured_gltf(uri="data:image/png;base64,iVBOR*w0KGgo!!")),
         "the texture image 0 of material material0 is a data URI whose base64 text is broken",
         "warning"),
    Case("gltf texture as a data uri of a text", "mesh",
         given("skin.gltf", textured_gltf(uri="data:image/png;base64,aGVsbG8gd29ybGQ=",
                                          name="skin")),
         "the texture skin of material material0 is not an image", "warning"),
    # --- misleading sentences
    Case("text ply with fewer vertices than its header claims", "mesh",
         given("short.ply", ply_ascii(TRIANGLE * 2, [[0, 1, 2], [3, 4, 5]]).replace(
             "element vertex 6", "element vertex 8") + "\n\n\n"),
         "is truncated; its header announces 8 vertices and 2 faces, but its text ends"),
    Case("text ply whose header never ends", "mesh",
         given("open.ply", ply_ascii(TRIANGLE, [[0, 1, 2]]).replace("end_header\n", "")),
         "is truncated or corrupt; its PLY header never ends (there is no end_header line in "
         "its 187 bytes)"),
    Case("binary ply cut inside its header", "mesh",
         given("cut.ply", ply_binary(TRIANGLE, [[0, 1, 2]])[:70]),
         "its PLY header never ends (there is no end_header line in its 70 bytes)"),
    Case("sparse terabyte ply whose header never ends", "mesh",
         given("vast.ply", Sparse(10**12, b"ply\nformat ascii 1.0\ncomment scanned\n")),
         "is corrupt; its PLY header never ends (there is no end_header line in its first "
         "16.8 MB"),
    # look files: each refused with one sentence naming the file
    Case("look that is a session", "look", given("l.json", session()),
         "l.json: is not a celviewer look"),
    Case("look from a newer celviewer", "look",
         given("l.json", look().replace('"version": 1', '"version": 7')), "newer celviewer"),
    Case("look with a bad shade colour", "look",
         given("l.json", look(shading={"shade_color": [2, 0, 0, 1]})),
         "l.json: shading.shade_color must have components in 0..1"),
    Case("look with the mesh in it", "look", given("l.json", look(mesh={"path": "a.obj"})),
         "l.json: has unknown key 'mesh'"),
    Case("look with a light's position", "look",
         given("l.json", look(lights=[{"vector": [0, 0, 1]}])),
         "lights[0] has unknown key 'vector'"),
    Case("look with a negative rim", "look", given("l.json", look(rim={"width": -1})),
         "rim.width must be between 0 and 1"),
    Case("look with a text intensity", "look",
         given("l.json", look(lights=[{"intensity": "bright"}])),
         "lights[0].intensity must be a finite number"),
    Case("look that is not JSON", "look", given("l.json", "{not json"), "not valid JSON"),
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


def test_a_ply_header_longer_than_the_first_block_is_read_and_checked(tmp_path: Path) -> None:
    """A header past the 64 kB every check reads first (a scanner's thousands of comment
    lines) is a header like any other: the mesh loads, and its counts are checked."""
    comments = "".join(f"comment scanner note {k}\n" for k in range(5000))
    text = ply_ascii(TRIANGLE, [[0, 1, 2]]).replace("format ascii 1.0\n",
                                                    "format ascii 1.0\n" + comments)
    assert len(text) > preflight.HEAD_BYTES
    path = tmp_path / "noted.ply"
    path.write_text(text)
    assert len(read_mesh(path).faces) == 1
    path.write_text(text.replace("element vertex 3", "element vertex 300"))
    with pytest.raises(MeshLoadError, match="its header announces 300 vertices and 1 face"):
        read_mesh(path)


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
