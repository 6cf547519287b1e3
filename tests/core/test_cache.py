"""The cache of derived arrays (core/cache.py): entries come back whole or not at all.

Hits and misses, every way an entry can be damaged (each refused, removed and made again),
the size limit (least recently used first), writers in several processes at once, Ctrl-C
while writing, and the interface other derived arrays plug into (``cached_arrays``).
"""

from __future__ import annotations

import json
import multiprocessing
import os
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from celviewer.core import cache as cache_module
from celviewer.core import files
from celviewer.core.cache import (
    ArrayCache,
    cached_arrays,
    default_cache,
    temporary_files,
)
from celviewer.core.files import WriteGate, stop_writes


def sample_arrays() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(3)
    return {
        "positions": rng.normal(size=(57, 3)).astype(np.float32),
        "faces": rng.integers(0, 57, size=(40, 3)).astype(np.uint32),
        "flags": rng.integers(0, 2, size=13).astype(bool),
        "empty": np.zeros((0, 6), dtype=np.int32),
        "scalar": np.array(2.5),
        "strided": np.arange(60, dtype=np.int64).reshape(6, 10)[:, ::3],
    }


def same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    return a.keys() == b.keys() and all(
        a[k].dtype == b[k].dtype and a[k].shape == b[k].shape and np.array_equal(a[k], b[k])
        for k in a)


def test_an_entry_comes_back_as_stored(tmp_path: Path) -> None:
    cache = ArrayCache(tmp_path)
    arrays = sample_arrays()
    assert cache.load("k") is None
    assert cache.store("k", arrays, {"note": [1, "two"]})
    entry = cache.load("k")
    assert entry is not None
    assert same(entry.arrays, arrays)
    assert entry.meta == {"note": [1, "two"]}
    entry.arrays["positions"][0, 0] = 7.0  # writable, and a copy of nothing on disk
    assert same(cache.load("k").arrays, arrays)
    assert (cache.stats.hits, cache.stats.misses, cache.stats.stored) == (2, 1, 1)


def test_keys_are_compared_not_only_hashed(tmp_path: Path) -> None:
    """An entry file put where another key's entry goes (a hash collision, a renamed file)
    is refused: the key's whole text is in the entry."""
    cache = ArrayCache(tmp_path)
    cache.store("first", sample_arrays())
    cache.path_for("first").replace(cache.path_for("second"))
    assert cache.load("second") is None
    assert cache.stats.refused == 1
    assert not cache.path_for("second").exists()


def _damage(path: Path, how: str) -> None:
    data = bytearray(path.read_bytes())
    if how == "truncated":
        data = data[: len(data) - 10]
    elif how == "payload bit":
        data[-5] ^= 0x10
    elif how == "header bit":
        data[30] ^= 0x01
    elif how == "magic":
        data[0:4] = b"JUNK"
    elif how == "garbage":
        data = bytearray(os.urandom(len(data)))
    elif how == "empty":
        data = bytearray()
    elif how == "grown":
        data += b"\0" * 64
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("how", ["truncated", "payload bit", "header bit", "magic", "garbage",
                                 "empty", "grown"])
def test_a_damaged_entry_is_refused_removed_and_made_again(tmp_path: Path, how: str) -> None:
    cache = ArrayCache(tmp_path)
    arrays = sample_arrays()
    made = []

    def make() -> dict[str, np.ndarray]:
        made.append(1)
        return arrays

    cached_arrays("mesh", "kind", {"angle": 30.0}, make, cache)
    path = next(iter(cache.entries())).path
    _damage(Path(path), how)
    again = cached_arrays("mesh", "kind", {"angle": 30.0}, make, cache)
    assert same(again, arrays)
    assert len(made) == 2 and cache.stats.refused == 1
    # the entry made again is whole
    assert same(cached_arrays("mesh", "kind", {"angle": 30.0}, make, cache), arrays)
    assert len(made) == 2


def test_a_flipped_byte_anywhere_in_an_entry_is_refused(tmp_path: Path) -> None:
    """Every byte is under a checksum: the magic, the header's length, the head's checksum,
    the header, its padding, each array and the gaps between them."""
    cache = ArrayCache(tmp_path)
    arrays = sample_arrays()
    cache.store("k", arrays, {"note": "meta"})
    path = cache.path_for("k")
    whole = path.read_bytes()
    (length,) = struct.unpack_from("<Q", whole, len(cache_module.MAGIC))
    header_end = len(cache_module.MAGIC) + 16 + length
    payload = json.loads(whole[header_end - length:header_end])["payload"]
    # the header has padding after it, and the arrays gaps between them
    assert len(whole) - payload > header_end and payload > sum(a.nbytes for a in arrays.values())
    accepted = []
    for offset in range(len(whole)):
        damaged = bytearray(whole)
        damaged[offset] ^= 0x20
        path.write_bytes(bytes(damaged))
        if cache.load("k") is not None:
            accepted.append(offset)
        assert not path.exists()  # refused entries are removed
    assert accepted == []
    assert cache.stats.refused == len(whole)
    path.write_bytes(whole)
    assert same(cache.load("k").arrays, arrays)


def _previous_version_entry(key: str, arrays: dict[str, np.ndarray]) -> bytes:
    """An entry as the previous version wrote it (b"CVCACHE1\\n", CRC-32 checksums), whole and
    valid in its own format."""
    payload, described = b"", []
    for name, array in arrays.items():
        payload += bytes(-len(payload) % 64)
        described.append({"name": name, "dtype": array.dtype.str, "shape": list(array.shape),
                          "offset": len(payload), "nbytes": array.nbytes})
        payload += array.tobytes()
    header = json.dumps({"key": key, "meta": {}, "arrays": described, "payload": len(payload),
                         "crc": zlib.crc32(payload)}, separators=(",", ":")).encode()
    head = b"CVCACHE1\n" + struct.pack("<QI", len(header), zlib.crc32(header)) + header
    return head + bytes(-len(head) % 64) + payload


def test_an_entry_of_the_previous_format_is_made_again_not_misread(tmp_path: Path) -> None:
    cache = ArrayCache(tmp_path)
    arrays = sample_arrays()
    del arrays["strided"]
    cache.path_for("k").write_bytes(_previous_version_entry("k", arrays))
    assert cache.load("k") is None and cache.stats.refused == 1
    assert not cache.path_for("k").exists()
    # through the interface derived arrays use: made again, stored in the new format
    made = []

    def make() -> dict[str, np.ndarray]:
        made.append(1)
        return arrays

    derived_key = cache_module.entry_key("derived", "mesh", "kind", {})
    cache.path_for(derived_key).write_bytes(_previous_version_entry(derived_key, arrays))
    assert same(cached_arrays("mesh", "kind", {}, make, cache), arrays) and made == [1]
    assert cache.path_for(derived_key).read_bytes().startswith(cache_module.MAGIC)
    assert same(cached_arrays("mesh", "kind", {}, make, cache), arrays) and made == [1]


def test_arrays_read_stay_whole_when_their_entry_is_replaced_or_removed(tmp_path: Path) -> None:
    """The payload is mapped: an entry renamed over (another process storing the key) or
    removed (the size limit) leaves the arrays already read as they were, and writing to
    them changes no file."""
    cache = ArrayCache(tmp_path)
    arrays = sample_arrays()
    cache.store("k", arrays)
    entry = cache.load("k")
    assert entry is not None
    entry.arrays["faces"][:] = 0
    cache.store("k", {"positions": np.ones((57, 3), dtype=np.float32)})
    assert same(cache.load("k").arrays, {"positions": np.ones((57, 3), dtype=np.float32)})
    cache.clear()
    assert not entry.arrays["faces"].any()
    assert np.array_equal(entry.arrays["positions"], arrays["positions"])


def test_cached_arrays_key_is_the_mesh_kind_and_every_setting(tmp_path: Path) -> None:
    cache = ArrayCache(tmp_path)
    calls: list[tuple] = []

    def maker(tag: str):
        def make() -> dict[str, np.ndarray]:
            calls.append((tag,))
            return {"value": np.array([len(calls)])}
        return make

    first = cached_arrays("mesh A", "intersections", {"tolerance": 1e-6}, maker("a"), cache)
    assert cached_arrays("mesh A", "intersections", {"tolerance": 1e-6}, maker("b"),
                         cache)["value"][0] == first["value"][0]
    cached_arrays("mesh A", "intersections", {"tolerance": 1e-5}, maker("c"), cache)
    cached_arrays("mesh B", "intersections", {"tolerance": 1e-6}, maker("d"), cache)
    cached_arrays("mesh A", "creases", {"tolerance": 1e-6}, maker("e"), cache)
    assert [c[0] for c in calls] == ["a", "c", "d", "e"]
    # a mesh without a key (not read from a file) is never cached
    cached_arrays(None, "intersections", {}, maker("f"), cache)
    cached_arrays(None, "intersections", {}, maker("g"), cache)
    assert [c[0] for c in calls][-2:] == ["f", "g"]


def test_the_size_limit_drops_the_least_recently_used(tmp_path: Path) -> None:
    one = {"data": np.zeros(100_000, dtype=np.uint8)}
    cache = ArrayCache(tmp_path, limit_bytes=350_000)
    for key in ("a", "b", "c"):
        assert cache.store(key, one)
        os.utime(cache.path_for(key), (1000 + ord(key),) * 2)  # a, then b, then c
    assert cache.load("a") is not None  # a hit renews it: b is now the oldest
    assert cache.store("d", one)
    assert cache.path_for("b").exists() is False
    assert all(cache.path_for(k).exists() for k in ("a", "c", "d"))
    assert cache.size() <= cache.limit_bytes and cache.stats.evicted == 1
    # an entry larger than the whole limit is not written at all
    assert not cache.store("huge", {"data": np.zeros(400_000, dtype=np.uint8)})
    assert not cache.path_for("huge").exists()


def test_objects_are_not_kept(tmp_path: Path) -> None:
    cache = ArrayCache(tmp_path)
    assert not cache.store("k", {"objects": np.array([{"a": 1}], dtype=object)})
    assert cache.entries() == []


def test_writes_stopped_by_ctrl_c_leave_nothing(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    # this test's own gate, put back as it was after (use_write_gate would shut the old one)
    monkeypatch.setattr(files, "_GATE", WriteGate())
    stop_writes()
    assert not ArrayCache(tmp_path).store("k", sample_arrays())
    assert list(tmp_path.iterdir()) == []


def test_a_folder_that_cannot_be_written_costs_nothing_but_the_entry(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    cache = ArrayCache(blocker / "cache")
    assert not cache.store("k", sample_arrays())
    assert cache.load("k") is None
    assert cached_arrays("m", "k", {}, lambda: {"x": np.ones(2)}, cache)["x"].tolist() == [1, 1]


def _writer(folder: str, worker: int, rounds: int) -> None:
    cache = ArrayCache(Path(folder), limit_bytes=3_000_000)
    rng = np.random.default_rng(worker)
    for turn in range(rounds):
        key = f"key {turn % 3}"
        value = int(rng.integers(0, 1000))
        # every entry is self-consistent: its arrays all hold one value, named in the meta
        arrays = {"a": np.full(40_000 + 1000 * worker, value, dtype=np.int32),
                  "b": np.full(7, value, dtype=np.float64)}
        cache.store(key, arrays, {"value": value})
        entry = cache.load(f"key {(turn + 1) % 3}")
        if entry is not None:
            expected = entry.meta["value"]
            assert (entry.arrays["a"] == expected).all()
            assert (entry.arrays["b"] == expected).all()
    assert cache.stats.refused == 0, "a reader saw part of an entry"


def test_processes_writing_and_reading_at_once_see_whole_entries(tmp_path: Path) -> None:
    """``--jobs`` workers share the cache: entries are renamed into place whole, so a reader
    sees an old entry or a new one, never half of one, and no temporary file stays."""
    context = multiprocessing.get_context("spawn")
    workers = [context.Process(target=_writer, args=(str(tmp_path), n, 25)) for n in range(3)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(timeout=300)
    assert [w.exitcode for w in workers] == [0, 0, 0]
    cache = ArrayCache(tmp_path)
    for key in ("key 0", "key 1", "key 2"):
        entry = cache.load(key)
        assert entry is not None and (entry.arrays["a"] == entry.meta["value"]).all()
    assert list(temporary_files(tmp_path)) == []
    assert cache.stats.refused == 0


def test_the_user_cache_follows_xdg_and_can_be_turned_off(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("CELVIEWER_CACHE_DIR", raising=False)
    monkeypatch.setenv("CELVIEWER_CACHE", "on")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("CELVIEWER_CACHE_MB", "12")
    cache = default_cache()
    assert cache is not None
    assert cache.folder == tmp_path / "celviewer" / "prepared"
    assert cache.limit_bytes == 12 << 20
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/path")  # the XDG spec: ignored
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert default_cache().folder == tmp_path / "home" / ".cache" / "celviewer" / "prepared"
    monkeypatch.setenv("CELVIEWER_CACHE_DIR", str(tmp_path / "elsewhere"))
    assert default_cache().folder == tmp_path / "elsewhere"
    monkeypatch.setenv("CELVIEWER_CACHE", "off")
    assert default_cache() is None


def test_code_version_follows_the_source(tmp_path: Path) -> None:
    version = cache_module.code_version("celviewer.core.geometry")
    assert version == cache_module.code_version("celviewer.core.geometry")
    assert version != cache_module.code_version("celviewer.core.io")
