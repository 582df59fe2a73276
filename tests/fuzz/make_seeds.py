"""Writes the seed inputs of the fuzz targets into tests/fuzz/corpus/<target>/seed-*: small
valid files of every encoding each reader supports, so that the fuzzer starts inside the
formats. Run from the repository root with posemotion installed; the corpus directories also
hold what longer fuzzing runs found (merged with ``FUZZ_MERGE=1 scripts/fuzz.sh``)."""

from __future__ import annotations

import struct
import sys
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion import linemod

ROOT = Path(__file__).resolve().parent / "corpus"


def write(target: str, name: str, data: bytes) -> None:
    d = ROOT / target
    d.mkdir(parents=True, exist_ok=True)
    (d / f"seed-{name}").write_bytes(data)


def tetrahedron() -> pm.Mesh:
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    colors = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [9, 9, 9]], np.uint8)
    return pm.Mesh(v, f, normals=v - 0.25, colors=colors)


def ply_seeds(tmp: Path) -> None:
    mesh = tetrahedron()
    for binary in (False, True):
        path = tmp / "m.ply"
        mesh.save_ply(str(path), binary=binary)
        write("ply", "binary.ply" if binary else "ascii.ply", path.read_bytes())
    big_endian = (
        b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        + struct.pack(">9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
        + struct.pack(">B3i", 3, 0, 1, 2)
    )
    write("ply", "big_endian.ply", big_endian)


def obj_seeds() -> None:
    text = (
        "# a square of two triangles\nmtllib none.mtl\no square\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 0.5 0.5 0.5\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
        "f 1/1/1 2/2/1 3/3/1\nf -4//1 -2//1 -1//1\nf 1 3 4\n"
    )
    write("obj", "square.obj", text.encode())
    write("obj", "quad.obj", b"v 0 0 0\r\nv 1 0 0\r\nv 1 1 0\r\nv 0 1 0\r\nf 1 2 3 4\r\n")


def pcd_header(fields: str, sizes: str, types: str, n: int, data: str) -> bytes:
    count = " ".join("1" for _ in fields.split())
    return (
        f"# .PCD v0.7\nVERSION 0.7\nFIELDS {fields}\nSIZE {sizes}\nTYPE {types}\nCOUNT {count}\n"
        f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
    ).encode()


def lzf_literals(raw: bytes) -> bytes:
    """LZF stream of literal runs only (control byte c < 32: c + 1 literal bytes follow)."""
    out = bytearray()
    for i in range(0, len(raw), 32):
        chunk = raw[i : i + 32]
        out += bytes([len(chunk) - 1]) + chunk
    return bytes(out)


def pcd_seeds() -> None:
    pts = np.array([[0.0, 0.1, 0.2], [0.3, 0.4, 0.5], [0.6, 0.7, 0.8], [1.0, -1.0, 2.0]], np.float32)
    rgb = np.array([0x00FF0000, 0x0000FF00, 0x000000FF, 0x00808080], np.uint32).view(np.float32)
    ascii_rows = "".join(f"{x:g} {y:g} {z:g}\n" for x, y, z in pts)
    write("pcd", "ascii.pcd", pcd_header("x y z", "4 4 4", "F F F", 4, "ascii") + ascii_rows.encode())
    table = np.column_stack([pts, rgb]).astype(np.float32)
    write("pcd", "binary.pcd", pcd_header("x y z rgb", "4 4 4 4", "F F F F", 4, "binary") + table.tobytes())
    # binary_compressed stores the fields one after another (x of every point, then y, ...)
    columns = np.ascontiguousarray(table.T).tobytes()
    packed = lzf_literals(columns)
    body = struct.pack("<II", len(packed), len(columns)) + packed
    write("pcd", "compressed.pcd", pcd_header("x y z rgb", "4 4 4 4", "F F F F", 4, "binary_compressed") + body)
    normals = pcd_header("x y z normal_x normal_y normal_z", "4 4 4 4 4 4", "F F F F F F", 2, "ascii")
    write("pcd", "normals.pcd", normals + b"0 0 0 0 0 1\n1 1 1 0 1 0\n")


def detector_seeds(tmp: Path) -> None:
    rng = np.random.default_rng(3)
    color = (rng.random((48, 64, 3)) * 255).astype(np.uint8)
    mask = np.zeros((48, 64), np.uint8)
    mask[12:36, 16:48] = 1
    depth = np.full((48, 64), 800, np.uint16)
    K = np.array([[60.0, 0, 32], [0, 60.0, 24], [0, 0, 1]])
    T = np.eye(4)
    T[2, 3] = 0.8
    for name, modalities in (("gradient", ("color_gradient",)), ("all", linemod.MODALITIES)):
        det = linemod.Detector(modalities=modalities, T=(2, 4), num_features=16)
        det.add_template("a", color, mask, depth=depth, K=K, T_cam_obj=T)
        path = tmp / "d.pmd"
        det.save(str(path))
        write("detector", f"{name}.pmd", path.read_bytes())


def image_seeds(tmp: Path) -> None:
    import cv2

    rng = np.random.default_rng(5)
    img = (rng.random((8, 8, 3)) * 255).astype(np.uint8)
    path = tmp / "i.png"
    pm.io.write_png(str(path), img)
    write("image", "rgb.png", path.read_bytes())
    pm.io.write_png(str(path), (rng.random((6, 5)) * 65535).astype(np.uint16))
    write("image", "depth.png", path.read_bytes())
    ok, jpeg = cv2.imencode(".jpg", img)
    assert ok
    write("image", "small.jpg", jpeg.tobytes())
    ok, progressive = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_PROGRESSIVE, 1])
    write("image", "progressive.jpg", progressive.tobytes())


def main() -> int:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        ply_seeds(tmp)
        obj_seeds()
        pcd_seeds()
        detector_seeds(tmp)
        image_seeds(tmp)
    for target in sorted(p.name for p in ROOT.iterdir()):
        print(target, len(list((ROOT / target).iterdir())), "files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
