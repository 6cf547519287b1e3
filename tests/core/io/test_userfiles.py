"""One error type, one formatter, one reader for user files and one for versioned JSON."""

from __future__ import annotations

import pickle

import pytest

from celviewer.core.errors import CelviewerError, MeshLoadError, RampError, first_line
from celviewer.core.userfiles import read_user_file, read_user_head, read_versioned_json


def test_an_error_keeps_the_file_and_the_problem_apart() -> None:
    error = MeshLoadError("cow.obj", "no such file")
    assert (error.file, error.problem, str(error)) == ("cow.obj", "no such file",
                                                       "cow.obj: no such file.")
    whole = CelviewerError("no mesh given: name a mesh file.")
    assert (whole.file, str(whole)) == (None, "no mesh given: name a mesh file.")
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is MeshLoadError and (again.file, again.problem) == (error.file,
                                                                         error.problem)


def test_first_line() -> None:
    assert first_line(ValueError("  one\ntwo  ")) == "one"
    assert first_line(ValueError("")) == "ValueError"
    assert first_line(ValueError(" "), "error") == "error"


def test_user_files_fail_with_one_sentence_naming_them(tmp_path) -> None:
    (tmp_path / "folder.txt").mkdir()
    (tmp_path / "blank.txt").write_text(" \n")
    (tmp_path / "big.txt").write_bytes(b"x" * (3 * 1024 * 1024))
    expected = {
        "nowhere.txt": "nowhere.txt: no such ramp file.",
        "folder.txt": "folder.txt: is a folder, not a ramp file.",
        "blank.txt": "blank.txt: the ramp file is empty.",
        "big.txt": "big.txt: is 3 MB, far too large to be a ramp file.",
    }
    for name, sentence in expected.items():
        with pytest.raises(RampError) as caught:
            read_user_file(tmp_path / name, RampError, "ramp file", max_bytes=1024 * 1024)
        assert str(caught.value) == sentence
    with pytest.raises(MeshLoadError, match=r"^blank.txt: the file is empty \(it holds only "):
        read_user_head(tmp_path / "blank.txt", MeshLoadError)
    assert read_user_head(tmp_path / "big.txt", MeshLoadError, head_bytes=4) == (
        b"xxxx", 3 * 1024 * 1024)


@pytest.mark.parametrize(("text", "problem"), [
    (b"{", "is not valid JSON (line 1: Expecting property name enclosed in double quotes)"),
    (b"[" * 100_000, "is not valid JSON (nested too deeply)"),
    (b"\xff\xfe", "is not a text file, so not a celviewer thing"),
    (b'{"a": 1}', 'is not a celviewer thing (no "format": "celviewer-thing")'),
    (b'{"format": "celviewer-thing"}', "has no thing version"),
    (b'{"format": "celviewer-thing", "version": 3}',
     "was written by a newer celviewer (thing version 3, this one reads up to 2)"),
    (b'{"format": "celviewer-thing", "version": 0}', "has an unknown thing version 0"),
])
def test_versioned_json_refusals(tmp_path, text: bytes, problem: str) -> None:
    path = tmp_path / "doc.json"
    path.write_bytes(text)
    with pytest.raises(RampError) as caught:
        read_versioned_json(path, RampError, format_key="celviewer-thing", kind="thing", current=2)
    assert (caught.value.file, caught.value.problem) == ("doc.json", problem)


def test_versioned_json_reads_a_document(tmp_path) -> None:
    path = tmp_path / "doc.json"
    path.write_bytes(b'\xef\xbb\xbf{"format": "celviewer-thing", "version": 2, "x": [1]}')
    document, version = read_versioned_json(path, RampError, format_key="celviewer-thing",
                                            kind="thing", current=2)
    assert version == 2 and document["x"] == [1]
