"""Readers and writers under hostile files: PCD files that would crash PCL, paths that are not
regular files, NUL bytes in names, truncated or bit-flipped PNG and JPEG files, and atomic
writes that never leave a partial file behind."""

from __future__ import annotations

import os
import struct
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion.io import write_atomically

CORPUS = Path(__file__).resolve().parents[2] / "fuzz" / "corpus"


def _pcd(fields="x y z", sizes="4 4 4", types="F F F", width=2, height=1, points=None, data="ascii", extra=""):
    points = width * height if points is None else points
    return (
        f"VERSION 0.7\nFIELDS {fields}\nSIZE {sizes}\nTYPE {types}\nCOUNT {' '.join('1' for _ in fields.split())}\n"
        f"WIDTH {width}\nHEIGHT {height}\n{extra}POINTS {points}\nDATA {data}\n"
    ).encode()


@pytest.mark.parametrize(
    "content, needle",
    [
        (b"", "empty file at byte 0"),
        (bytes(range(256)) * 4, "binary byte in the header"),
        (b"# only a comment\n", "header ends without a DATA line"),
        (_pcd(sizes="4 4 3") + b"0 0 0\n1 1 1\n", "SIZE of field 'z' is 3"),
        (_pcd(types="F F Q") + b"0 0 0\n1 1 1\n", "TYPE of field 'z' is 'Q'"),
        (_pcd(types="F F I", sizes="4 4 16") + b"", "exceeds 8"),
        (_pcd(fields="x y", sizes="4 4", types="F F") + b"0 0\n", "field z is missing"),
        (_pcd(sizes="4 4") + b"0 0 0\n", "FIELDS, SIZE and TYPE list 3, 2 and 3"),
        (_pcd(points=5) + b"0 0 0\n1 1 1\n", "POINTS 5 does not equal WIDTH 2 x HEIGHT 1"),
        (_pcd(width=0) + b"", "(or is 0)"),
        (_pcd() + b"0 0 0\n", "truncated: 1 of 2 points present"),
        (_pcd() + b"0 0 0\n1 1\n", "point 1 has 2 values, the header declares 3"),
        (_pcd() + b"0 0 0\n1 one 1\n", "non-number 'one'"),
        (_pcd(data="binary") + b"\0" * 23, "the data needs 24 bytes after the header, the file has 23"),
        (_pcd(data="binary_compressed") + struct.pack("<II", 4, 999) + b"abcd", "uncompressed size 999"),
        (_pcd(data="binary_compressed") + struct.pack("<II", 99, 24) + b"abcd", "compressed size 99"),
        (_pcd(data="zip") + b"", "unknown DATA encoding 'zip'"),
        (_pcd().replace(b"POINTS 2\n", b"") + b"0 0 0\n1 1 1\n", "no POINTS line"),
        (b" \n" + _pcd() + b"0 0 0\n1 1 1\n", "blank line in the header"),
        (_pcd().replace(b"SIZE", b"\t\r\nSIZE") + b"0 0 0\n1 1 1\n", "blank line in the header"),
        (_pcd().replace(b"HEIGHT 1\n", b"") + b"0 0 0\n1 1 1\n", "no HEIGHT line"),
        (_pcd(width=1 << 40) + b"", "exceeds 134217728"),
        (_pcd(extra="COLOR red\n") + b"0 0 0\n1 1 1\n", "unexpected header line 'COLOR red'"),
    ],
)
def test_pcd_files_that_would_crash_pcl_are_refused_with_the_offset(tmp_path, content, needle):
    path = tmp_path / "bad.pcd"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="corrupt PCD file") as info:
        pm.read_point_cloud(str(path))
    assert needle in str(info.value)
    assert " at byte " in str(info.value)


@pytest.mark.parametrize("seed", sorted(p.name for p in (CORPUS / "pcd").glob("seed-*")))
def test_every_pcd_encoding_still_reads(seed):
    cloud = pm.read_point_cloud(str(CORPUS / "pcd" / seed))
    assert cloud.points.shape[0] in (2, 4)
    assert np.all(np.isfinite(cloud.points))


def test_compressed_and_binary_pcd_give_the_same_points():
    a = pm.read_point_cloud(str(CORPUS / "pcd" / "seed-binary.pcd"))
    b = pm.read_point_cloud(str(CORPUS / "pcd" / "seed-compressed.pcd"))
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.colors, b.colors)


@pytest.mark.parametrize("reader", ["read_point_cloud", "read_color", "read_depth", "mesh"])
def test_a_directory_is_refused_at_once_by_every_reader(tmp_path, reader):
    folder = tmp_path / "x.pcd" if reader == "read_point_cloud" else tmp_path / "x.ply"
    folder.mkdir()
    call = {
        "read_point_cloud": lambda: pm.read_point_cloud(str(folder)),
        "read_color": lambda: pm.io.read_color(str(folder)),
        "read_depth": lambda: pm.io.read_depth(str(folder)),
        "mesh": lambda: pm.Mesh.load(str(folder)),
    }[reader]
    with pytest.raises(ValueError, match="is a directory|not a regular file|no such file"):
        call()


def test_a_fifo_is_refused_instead_of_blocking(tmp_path):
    fifo = tmp_path / "pipe.pcd"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="not a regular file"):
        pm.read_point_cloud(str(fifo))


@pytest.mark.parametrize(
    "call",
    [
        lambda p: pm.read_point_cloud(p + ".pcd"),
        lambda p: pm.io.read_color(p + ".png"),
        lambda p: pm.io.write_png(p + ".png", np.zeros((2, 2), np.uint8)),
        lambda p: pm.Mesh.load(p + ".ply"),
        lambda p: write_atomically(p + ".txt", "x"),
    ],
)
def test_a_nul_byte_in_a_path_is_refused_not_cut(tmp_path, call):
    with pytest.raises(ValueError, match="NUL byte"):
        call(str(tmp_path / "name\0hidden"))
    assert list(tmp_path.iterdir()) == []  # nothing written under the cut name


def _png(tmp_path) -> bytes:
    path = tmp_path / "good.png"
    pm.io.write_png(str(path), (np.arange(48 * 64 * 3) % 251).astype(np.uint8).reshape(48, 64, 3))
    return path.read_bytes()


def test_truncated_and_bit_flipped_pngs_are_refused_with_the_offset(tmp_path):
    good = _png(tmp_path)
    cases = {
        "truncated": (good[: len(good) // 2], "runs past the end of the file|truncated: no IEND"),
        "no IEND": (good[:-12], "truncated: no IEND chunk"),
        "flipped": (good[:60] + bytes([good[60] ^ 1]) + good[61:], "CRC mismatch in chunk IDAT"),
        "no IHDR": (good[:12] + b"IHDX" + good[16:], "chunk type|first chunk"),
    }
    for name, (data, needle) in cases.items():
        path = tmp_path / f"{name.replace(' ', '_')}.png"
        path.write_bytes(data)
        with pytest.raises(ValueError, match=r"corrupt PNG file \(.* at byte \d+\)") as info:
            pm.io.read_color(str(path))
        assert any(n in str(info.value) for n in needle.split("|")), (name, info.value)


def test_a_truncated_jpeg_is_refused_not_decoded_grey(tmp_path):
    cv2 = pytest.importorskip("cv2")
    img = (np.random.default_rng(0).random((64, 64, 3)) * 255).astype(np.uint8)
    ok, data = cv2.imencode(".jpg", img)
    assert ok
    full = tmp_path / "full.jpg"
    full.write_bytes(data.tobytes())
    assert pm.io.read_color(str(full)).shape == (64, 64, 3)
    cut = tmp_path / "cut.jpg"
    cut.write_bytes(data.tobytes()[: len(data) * 2 // 3])
    with pytest.raises(ValueError, match=r"truncated JPEG file \(no end-of-image marker"):
        pm.io.read_color(str(cut))


def test_write_atomically_replaces_whole_files_and_cleans_up(tmp_path):
    path = tmp_path / "sub" / "out.csv"
    write_atomically(path, "a,b\n1,2\n")
    assert path.read_text() == "a,b\n1,2\n"
    write_atomically(path, b"\x00\x01")
    assert path.read_bytes() == b"\x00\x01"
    assert [p.name for p in path.parent.iterdir()] == ["out.csv"]
    with pytest.raises(ValueError, match="is a directory"):
        write_atomically(tmp_path / "sub", "x")


def test_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "keep.txt"
    path.write_text("old")

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", fail)
    with pytest.raises(OSError, match="No space left"):
        write_atomically(path, "new and longer")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.txt"]


def test_the_pcd_inputs_that_crashed_pcl_in_fuzzing_are_read_or_refused():
    """Inputs the fuzzer found crashing PCL's reader (tests/fuzz/corpus/pcd/regression-*): each
    is refused with the problem named, or read as the points its header declares."""
    found = sorted((CORPUS / "pcd").glob("regression-*"))
    assert len(found) >= 3
    refused = 0
    for path in found:
        try:
            cloud = pm.read_point_cloud(str(path))
        except ValueError as exc:
            assert "corrupt PCD file" in str(exc)
            refused += 1
        else:
            assert cloud.points.shape == (4, 3)
    assert refused >= 2  # no POINTS line, a blank header line


@pytest.mark.parametrize(
    "path",
    [
        CORPUS / "pcd" / "seed-binary.pcd",
        CORPUS / "pcd" / "seed-compressed.pcd",
        Path(__file__).resolve().parents[2] / "data" / "bunny_icp" / "bun0.pcd",
    ],
)
def test_pcd_points_and_colours_agree_with_open3d(path):
    o3d = pytest.importorskip("open3d")
    ours = pm.read_point_cloud(str(path))
    theirs = o3d.io.read_point_cloud(str(path), remove_nan_points=False, remove_infinite_points=False)
    np.testing.assert_allclose(ours.points, np.asarray(theirs.points), atol=1e-6)
    if theirs.has_colors():
        np.testing.assert_array_equal(ours.colors, np.round(np.asarray(theirs.colors) * 255).astype(np.uint8))
