#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""How the CUDA backend's frame grows with the mesh and with the image
(issue 18, item 3), from the tables run_gpu_scale.sh wrote (scale.md):
frame time (bytes mode where measured) and device memory against the number
of tetrahedra at 1024^2, and frame time against pixels on the 1.31M mesh,
on log-log axes with the fitted slopes in the legend.

    /usr/bin/python3 bench/gpu/plot_scale.py bench/gpu/results/2026-12-20-h200-peers/scale.md
    # writes scale.png beside it
"""
import math
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def rows(path):
    """bench_gpu rows of scale.md as dicts, with the card's peak memory of their section."""
    out, cols, peak = [], None, None
    for line in Path(path).read_text().splitlines():
        m = re.match(r"### .*peak memory in use (\d+) MiB", line)
        if m:
            peak = float(m.group(1))
        elif line.startswith("| tets |"):
            cols = [c.strip() for c in line.strip("|").split("|")]
        elif cols and line.startswith("| ") and not line.startswith("|---"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            row = dict(zip(cols, cells))
            row["peak"] = peak
            out.append(row)
    return out


def slope(xs, ys):
    """Least-squares slope of log y against log x."""
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


def main(path):
    data = rows(path)
    tets = lambda r: float(r["tets"].rstrip("M")) * 1e6
    side = lambda r: int(r["image"].split("^")[0])
    by_mesh = sorted((r for r in data if side(r) == 1024 and "bytes" in r["image"]), key=tets)
    by_image = sorted((r for r in data if abs(tets(r) - 1.31e6) < 1e5 and "bytes" not in r["image"]),
                      key=side)
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    x = [tets(r) for r in by_mesh]
    for key, label in (("GPU ms (wall)", "frame"), ("extract", "count + emit"), ("effect", "effect"),
                       ("sort", "sort"), ("composite", "composite")):
        y = [float(r[key]) for r in by_mesh]
        ax[0].loglog(x, y, "o-", label=f"{label} (slope {slope(x, y):.2f})")
    ax[0].set(xlabel="tetrahedra", ylabel="ms", title="1024², bytes mode: time against tetrahedra")
    mem = [float(r["device MiB"]) / 1024 for r in by_mesh]
    peak = [r["peak"] / 1024 for r in by_mesh]
    ax[1].loglog(x, mem, "o-", label=f"backend's count (slope {slope(x, mem):.2f})")
    ax[1].loglog(x, peak, "s--", label=f"card's peak in use (slope {slope(x, peak):.2f})")
    ax[1].set(xlabel="tetrahedra", ylabel="GiB", title="device memory against tetrahedra")
    px = [side(r) ** 2 for r in by_image]
    for key, label in (("GPU ms (wall)", "frame"), ("composite", "composite"), ("sort", "sort")):
        y = [float(r[key]) for r in by_image]
        ax[2].loglog(px, y, "o-", label=f"{label} (slope {slope(px, y):.2f})")
    ax[2].set(xlabel="pixels", ylabel="ms", title="1.31M tetrahedra, floats: time against pixels")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    out = Path(path).with_name("scale.png")
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scale.md")
