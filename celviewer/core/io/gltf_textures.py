"""Why a glTF material's base-colour texture did not arrive, in words naming the texture.

trimesh drops an image it cannot decode without a word (a data URI whose base64 is broken,
bytes that are not an image, a header declaring a picture too large to decode, a KTX2 /
Basis texture it skips by its MIME type). Once a file is read, ``texture_problems`` looks
again at the images of the materials that ended up without their texture, and says for
each what is wrong with it. Images in files beside the document are the resolver's to
report (``scene.resolver_warnings``) unless it never saw them.
"""

from __future__ import annotations

import base64
import binascii
import io
import struct
from collections.abc import Callable
from pathlib import Path
from typing import Any
from urllib.parse import unquote_to_bytes

from celviewer.core.errors import describe_error
from celviewer.core.io.textures import IMAGE_SUFFIXES, texture_size_problem

_KTX2 = b"\xabKTX 20\xbb\r\n\x1a\n"
_GLB_BIN = 0x004E4942


def _items(document: dict[str, Any], key: str) -> list[Any]:
    value = document.get(key)
    return value if isinstance(value, list) else []


def _image_index(texture: Any) -> int | None:
    """The image a texture shows: its ``source``, or the source of an image extension
    (``EXT_texture_webp``, ``KHR_texture_basisu``) when it has none of its own."""
    if not isinstance(texture, dict):
        return None
    source = texture.get("source")
    if isinstance(source, int) and not isinstance(source, bool):
        return source
    for extension in (texture.get("extensions") or {}).values() \
            if isinstance(texture.get("extensions"), dict) else []:
        if isinstance(extension, dict) and isinstance(extension.get("source"), int):
            return int(extension["source"])
    return None


def image_label(image: Any, index: int) -> str:
    """How messages name an image: its file, its ``name``, or its number."""
    if isinstance(image, dict):
        uri = image.get("uri")
        if isinstance(uri, str) and uri and not uri.startswith("data:"):
            return uri
        name = image.get("name")
        if isinstance(name, str) and name.strip():
            return name.strip()
    return f"image {index}"


def _data_uri(uri: str) -> bytes:
    """The bytes of a ``data:`` URI; ``ValueError`` saying what is wrong with it."""
    header, comma, payload = uri.partition(",")
    if not comma:
        raise ValueError("is a data URI without its ',' before the data")
    if header.endswith(";base64"):
        try:
            return base64.b64decode(payload.strip(), validate=True)
        except (binascii.Error, ValueError) as error:
            raise ValueError(f"is a data URI whose base64 text is broken ({error})") from None
    return unquote_to_bytes(payload)


def bytes_problem(data: bytes) -> str | None:
    """Why these bytes are no texture celviewer can decode, if they are not."""
    if data.startswith(_KTX2):
        return "is a KTX2 (Basis Universal) texture, which celviewer cannot decode"
    from PIL import Image

    try:
        with Image.open(io.BytesIO(data)) as image:
            problem = texture_size_problem(*image.size)
            if problem:
                return problem
            image.load()
    except Image.DecompressionBombError:
        return "declares far more pixels than can be decoded safely (a decompression bomb)"
    except Image.UnidentifiedImageError:
        return "is not an image (not PNG, JPEG or another format celviewer reads)"
    except MemoryError:
        return "is too large an image to decode in the memory available"
    except Exception as error:
        return f"is a damaged image ({describe_error(error)})"
    return None


def _view_bytes(document: dict[str, Any], index: Any, glb_bin: Callable[[int, int], bytes],
                read_uri: Callable[[str], bytes]) -> bytes:
    view = _items(document, "bufferViews")[index]
    buffer = _items(document, "buffers")[view["buffer"]]
    start, length = int(view.get("byteOffset", 0)), int(view["byteLength"])
    uri = buffer.get("uri")
    if uri is None:
        return glb_bin(start, length)
    data = _data_uri(uri) if uri.startswith("data:") else read_uri(uri)
    return data[start:start + length]


def _image_problem(document: dict[str, Any], image: Any,
                   glb_bin: Callable[[int, int], bytes],
                   read_uri: Callable[[str], bytes]) -> str | None:
    if not isinstance(image, dict):
        return "is not an image entry of the document"
    uri = image.get("uri")
    if image.get("mimeType") == "image/ktx2" or (isinstance(uri, str) and
                                                 uri.lower().endswith(".ktx2")):
        return bytes_problem(_KTX2)
    try:
        if isinstance(uri, str) and uri.startswith("data:"):
            data = _data_uri(uri)
        elif isinstance(uri, str):
            if uri.lower().endswith(IMAGE_SUFFIXES):
                return None  # a file beside the document: the resolver said why
            data = read_uri(uri)
        elif "bufferView" in image:
            data = _view_bytes(document, image["bufferView"], glb_bin, read_uri)
        else:
            return "has neither a file, a data URI nor a buffer view"
    except ValueError as error:
        return str(error)
    except (OSError, KeyError, IndexError, TypeError, AttributeError) as error:
        return f"cannot be read ({describe_error(error)})"
    if not data:
        return "is empty"
    return bytes_problem(data)


def _glb_reader(path: Path) -> Callable[[int, int], bytes]:
    """Reads ``length`` bytes at ``start`` of a GLB's binary chunk (nothing for a .gltf)."""

    def read(start: int, length: int) -> bytes:
        with path.open("rb") as handle:
            head = handle.read(20)
            if head[:4] != b"glTF":
                return b""
            handle.seek(20 + int.from_bytes(head[12:16], "little"))
            chunk_length, kind = struct.unpack("<II", handle.read(8))
            if kind != _GLB_BIN:
                return b""
            handle.seek(start, io.SEEK_CUR)
            return handle.read(max(min(length, chunk_length - start), 0))

    return read


def texture_problems(path: Path, document: dict[str, Any], materials: set[str],
                     read_uri: Callable[[str], bytes]) -> dict[str, tuple[str, str]]:
    """Material name -> (its base-colour texture's label, why it did not arrive), for the
    ``materials`` that ended up without their texture and that the resolver did not already
    report. ``read_uri`` reads a file beside the document (the folder-bound resolver's
    ``get``)."""
    found: dict[str, tuple[str, str]] = {}
    textures, images = _items(document, "textures"), _items(document, "images")
    glb_bin = _glb_reader(path)
    for number, material in enumerate(_items(document, "materials")):
        if not isinstance(material, dict):
            continue
        name = str(material.get("name") or f"material{number}")
        pbr = material.get("pbrMetallicRoughness")
        info = pbr.get("baseColorTexture") if isinstance(pbr, dict) else None
        if name not in materials or not isinstance(info, dict):
            continue
        texture_index = info.get("index")
        texture = textures[texture_index] if isinstance(texture_index, int) and \
            0 <= texture_index < len(textures) else None
        image_index = _image_index(texture)
        if image_index is None or not 0 <= image_index < len(images):
            found[name] = (f"texture {texture_index}", "names no image of the file")
            continue
        image = images[image_index]
        problem = _image_problem(document, image, glb_bin, read_uri)
        if problem:
            found[name] = (image_label(image, image_index), problem)
    return found
