#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Stacked per-stage GPU frame times (bench_gpu's tables) for the runs in
bench/gpu/ARCHIVE.md, 1.31M and 11.5M tetrahedra at 1024^2 in one pass.

The numbers are read from the result files the runs left, not typed in:
  run 2 code, same call as run 3: results/2026-12-15-h100/summary.txt (baseline rows)
  run 3 (H100):                   results/2026-12-15-h100/bench.md
  run 4 variant c (H200):         results/2026-12-15-h200-variants.txt
  run 10 (H100), floats and bytes: results/2026-12-15-h100-run10/bench.md

    /usr/bin/python3 bench/gpu/plot_stages.py   # writes results/2026-12-15-stages.png
"""
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = Path(__file__).resolve().parent
STAGES = ["project", "extract", "effect", "sort", "composite", "transfer"]


def rows(path, header_has=None):
    """bench_gpu markdown rows of a file as dicts (column name -> text)."""
    out, cols = [], None
    for line in Path(path).read_text().splitlines():
        if line.startswith("| tets |"):
            cols = [c.strip() for c in line.strip("|").split("|")]
            continue
        if cols and line.startswith("| ") and not line.startswith("|---"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if len(cells) == len(cols) and (header_has is None or header_has in cols):
                out.append(dict(zip(cols, cells)))
    return out


def pick(rs, tets, budget_ok):
    for r in rs:
        if r["tets"] == tets and r["image"] == "1024^2" and budget_ok(r["budget MiB"]):
            return r
    raise SystemExit(f"no {tets} row")


def main():
    res = HERE / "results"
    base = [r for r in rows(res / "2026-12-15-h100" / "summary.txt")
            if "pixels re-sorted" not in r and r["budget MiB"] == "16384"]
    run3 = rows(res / "2026-12-15-h100" / "bench.md")
    run4 = [r for r in rows(res / "2026-12-15-h200-variants.txt")
            if r["variant, round"].startswith("c")]
    run10 = rows(res / "2026-12-15-h100-run10" / "bench.md")
    bytes10 = [dict(r, image="1024^2") for r in run10 if r["image"] == "1024^2 bytes"]
    bars = []
    for tets in ["1.31M", "11.50M"]:
        bars.append((f"{tets}\nrun 2 code\nH100", pick(base, tets, lambda b: True)))
        bars.append((f"{tets}\nrun 3\nH100", pick(run3, tets, lambda b: b == "default")))
        bars.append((f"{tets}\nrun 4 (c)\nH200", pick(run4, tets, lambda b: b == "default")))
        bars.append((f"{tets}\nrun 10\nH100", pick(run10, tets, lambda b: b == "default")))
        bars.append((f"{tets}\nrun 10 bytes\nH100", pick(bytes10, tets, lambda b: b == "default")))
    fig, ax = plt.subplots(figsize=(12, 5))
    colors = ["#999999", "#4c72b0", "#55a868", "#c44e52", "#8172b2", "#ccb974"]
    for i, (label, r) in enumerate(bars):
        bottom = 0.0
        for s, c in zip(STAGES, colors):
            v = float(r[s])
            ax.bar(i, v, bottom=bottom, color=c, label=s if i == 0 else None)
            bottom += v
        ax.text(i, bottom + 0.4, r["GPU ms (wall)"], ha="center", fontsize=8)
    ax.axhline(10, color="k", lw=0.8, ls="--")
    ax.text(len(bars) - 0.5, 10.5, "10 ms target (1.3M)", ha="right", fontsize=8)
    ax.set_xticks(range(len(bars)))
    ax.set_xticklabels([b[0] for b in bars], fontsize=8)
    ax.set_ylabel("ms per frame (device stage times; wall on top)")
    ax.set_title("CUDA backend, wavelet at 1024², one pass: stage times")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    out = res / "2026-12-15-stages.png"
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
