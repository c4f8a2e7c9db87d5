#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""How well an emission order of a mesh's tetrahedra puts the cells a ray
crosses in depth order, which the CUDA composite restores per pixel with a
window of a few records (bench/gpu/ARCHIVE.md, 2026-12-25): for random rays
from an exported scene's camera through the mesh, whether a window of W
restores each ray's order, with the tetrahedra in mean-vertex-depth order
and in power-distance order (|eye - c|^2 - r^2 of their circumspheres, ties
by mean depth; Items.cuh's PowerOrderItem).

    ray_order.py SCENE_DIR [--rays 300] [--camera 1] [--windows 2,4]

SCENE_DIR: what cellproj_bench_vtk --export wrote (points.f32, tets.u32,
engine.txt). Needs numpy.
"""
import argparse
from pathlib import Path

import numpy as np


def load(scene, camera):
    tets = np.fromfile(scene / "tets.u32", dtype=np.uint32).reshape(-1, 4).astype(np.int64)
    points = np.fromfile(scene / "points.f32", dtype=np.float32).reshape(-1, 3).astype(np.float64)
    cams = [line.split() for line in (scene / "engine.txt").read_text().splitlines()
            if len(line.split()) == 12]
    c = np.array(cams[camera], dtype=float)
    return tets, points, c[0:3], c[3:6]


def keys(q, eye, focal):
    """Each tetrahedron's mean depth and power distance from the eye."""
    a, b, c = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0], q[:, 3] - q[:, 0]
    bc, ca, ab = np.cross(b, c), np.cross(c, a), np.cross(a, b)
    det = np.einsum("ij,ij->i", a, bc)
    la, lb, lc = (a * a).sum(1), (b * b).sum(1), (c * c).sum(1)
    u = (la[:, None] * bc + lb[:, None] * ca + lc[:, None] * ab) / (2 * det[:, None])
    power = ((q[:, 0] + u - eye) ** 2).sum(1) - (u * u).sum(1)
    forward = (focal - eye) / np.linalg.norm(focal - eye)
    mean = (q.mean(1) - eye) @ forward
    return mean.astype(np.float32), power.astype(np.float32)


def rank_of(order):
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    return rank


def entries(q, eye, d):
    """Each tetrahedron's entry and exit distance along the ray eye + t d."""
    t_in = np.full(len(q), -np.inf)
    t_out = np.full(len(q), np.inf)
    for f0, f1, f2, opp in ((1, 2, 3, 0), (0, 2, 3, 1), (0, 1, 3, 2), (0, 1, 2, 3)):
        A, B, C, O = q[:, f0], q[:, f1], q[:, f2], q[:, opp]
        n = np.cross(B - A, C - A)
        n *= np.sign(np.einsum("ij,ij->i", n, O - A))[:, None]  # inward
        num, den = np.einsum("ij,ij->i", n, eye - A), n @ d
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -num / den
        t_in = np.where(den > 0, np.maximum(t_in, t), t_in)
        t_out = np.where(den < 0, np.minimum(t_out, t), t_out)
        t_in = np.where((den == 0) & (num < 0), np.inf, t_in)
    return t_in, t_out


def window_restores(depths, w):
    held, released = [], -np.inf
    for x in depths:
        if x < released:
            return False
        held.append(x)
        held.sort()
        if len(held) >= w:
            released = held.pop(0)
    return True


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", type=Path)
    ap.add_argument("--rays", type=int, default=300)
    ap.add_argument("--camera", type=int, default=1)
    ap.add_argument("--windows", default="2,4")
    args = ap.parse_args()
    tets, points, eye, focal = load(args.scene, args.camera)
    q = points[tets]
    mean, power = keys(q, eye, focal)
    ranks = {"mean depth": rank_of(np.argsort(mean, kind="stable")),
             "power distance": rank_of(np.lexsort((mean, power)))}
    windows = [int(w) for w in args.windows.split(",")]
    ok = {(name, w): 0 for name in ranks for w in windows}
    rng = np.random.default_rng(2)
    centre, spread = points.mean(0), points.std(0).mean()
    rays = 0
    while rays < args.rays:
        d = centre + rng.normal(scale=spread, size=3) - eye
        d /= np.linalg.norm(d)
        t_in, t_out = entries(q, eye, d)
        hit = np.nonzero(t_in < t_out - 1e-9)[0]
        if len(hit) < 2:
            continue
        rays += 1
        for name, rank in ranks.items():
            depths = t_in[hit[np.argsort(rank[hit])]]
            for w in windows:
                ok[(name, w)] += window_restores(depths, w)
    print(f"{args.scene}: {rays} rays through the mesh from camera {args.camera}")
    for (name, w), n in ok.items():
        print(f"  {name}, window {w}: {n} rays in order")


if __name__ == "__main__":
    main()
