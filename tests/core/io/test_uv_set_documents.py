"""Which uv set each glTF primitive's base-colour texture is read with (``select_uv_sets``)."""

from __future__ import annotations

from celviewer.core.io.gltf_document import base_color_sets, select_uv_sets


def material(name: str, tex_coord: object = None) -> dict:
    info: dict = {"index": 0}
    if tex_coord is not None:
        info["texCoord"] = tex_coord
    return {"name": name, "pbrMetallicRoughness": {"baseColorTexture": info}}


def primitive(material_index: object, sets: int) -> dict:
    attributes = {"POSITION": 0, **{f"TEXCOORD_{n}": 10 + n for n in range(sets)}}
    return {"attributes": attributes, "material": material_index}


def test_each_primitive_takes_the_set_of_its_own_material() -> None:
    document = {
        "materials": [material("zero"), material("one", 1), material("two", 2),
                      material("odd", True), "not a material"],
        "meshes": [{"primitives": [primitive(0, 2), primitive(1, 2), primitive(2, 3),
                                   primitive(3, 2), primitive(None, 2), primitive([1], 2)]},
                   "not a mesh"]}
    assert base_color_sets(document) == {1: 1, 2: 2}
    selected, missing = select_uv_sets(document)
    assert missing == []
    first = [p["attributes"]["TEXCOORD_0"] for p in selected["meshes"][0]["primitives"]]
    assert first == [10, 11, 12, 10, 10, 10]
    # the document read is left as it was
    assert document["meshes"][0]["primitives"][1]["attributes"]["TEXCOORD_0"] == 10


def test_a_missing_set_is_reported_once_and_nothing_is_rewritten() -> None:
    document = {"materials": [material("skin", 1)],
                "meshes": [{"primitives": [primitive(0, 1), primitive(0, 1)]}]}
    assert select_uv_sets(document) == (None, [("skin", 1)])


def test_documents_without_other_sets_are_not_copied() -> None:
    for document in (None, [], {"materials": [material("zero", 0)]}, {"materials": 3}):
        assert select_uv_sets(document) == (None, [])
