#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Packs a scene that cellproj_bench_vtk --export wrote small enough to travel
to the GPU machine (a device call carries 64 MiB), and unpacks it there.

The 11.5M-tetrahedron wavelet's tets.u32 alone is 184 MB, and xz brings it
only to 28 MB; but a structured mesh's point ids repeat, cube after cube,
with a constant offset. So each id is stored as its difference from the id
LAG entries before it (LAG = 20: the four ids of a cube's five tetrahedra),
which xz then packs to almost nothing. The other files go as xz alone (the
small ones, scene.json, engine.txt and the images, as they are).

    scene_transport.py pack DIR OUT      # OUT/*.xz, plus the small files as they are
    scene_transport.py unpack OUT DIR
"""

import lzma
import shutil
import sys
from pathlib import Path

import numpy as np

LAG = 20
RAW = ("points.f32", "scalars.f32")


def pack(src, dst):
    dst.mkdir(parents=True, exist_ok=True)
    ids = np.fromfile(src / "tets.u32", dtype=np.uint32).astype(np.int64)
    n = ids.size
    padded = np.zeros(-(-n // LAG) * LAG, dtype=np.int64)
    padded[:n] = ids
    rows = padded.reshape(-1, LAG)
    delta = rows.copy()
    delta[1:] -= rows[:-1]
    header = np.array([n], dtype=np.int64).tobytes()
    (dst / "tets.u32.delta.xz").write_bytes(lzma.compress(header + delta.tobytes(), preset=9))
    for name in RAW:
        (dst / (name + ".xz")).write_bytes(lzma.compress((src / name).read_bytes(), preset=9))
    for f in src.iterdir():
        if f.suffix in (".json", ".txt", ".png"):
            shutil.copy2(f, dst / f.name)


def unpack(src, dst):
    dst.mkdir(parents=True, exist_ok=True)
    data = lzma.decompress((src / "tets.u32.delta.xz").read_bytes())
    n = int(np.frombuffer(data[:8], dtype=np.int64)[0])
    rows = np.frombuffer(data[8:], dtype=np.int64).reshape(-1, LAG)
    ids = np.cumsum(rows, axis=0).reshape(-1)[:n]
    ids.astype(np.uint32).tofile(dst / "tets.u32")
    for name in RAW:
        (dst / name).write_bytes(lzma.decompress((src / (name + ".xz")).read_bytes()))
    for f in src.iterdir():
        if f.suffix in (".json", ".txt", ".png"):
            shutil.copy2(f, dst / f.name)


def main(argv):
    if len(argv) != 4 or argv[1] not in ("pack", "unpack"):
        sys.exit(__doc__)
    (pack if argv[1] == "pack" else unpack)(Path(argv[2]), Path(argv[3]))


if __name__ == "__main__":
    main(sys.argv)
