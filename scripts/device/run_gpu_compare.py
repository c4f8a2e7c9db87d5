#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Run on the GPU machine, from the repository root: two bench_gpu builds of
the CUDA backend side by side on the same card, in one call (a policy of
engine/src/cuda/Tuning.cuh against the default, prepare_variants.sh). Each
case runs program A, then B, --rounds times in turn; the table keeps, per
row of bench_gpu's table (mesh, image), each build's fastest wall time
(median of its frames) with that run's stage times, and B / A. The first
round's first images of A and B are compared byte for byte.

  run_gpu_compare.py --a PROG --b PROG [--cases "ARGS;ARGS"] [--rounds 3]
                     [--deadline 400] [--name gpu-compare]

Files in $OUT: NAME.md, NAME.log and the first images (NAME-caseK-A.ppm).
"""
import argparse
import filecmp
import os
import shlex
import subprocess
import time

def table_rows(text):
    """bench_gpu's first table, as dicts by column name."""
    header, rows = None, []
    for line in text.splitlines():
        if not line.startswith("|"):
            if header and rows:
                break
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] == "tets":
            if header and rows:
                break
            header = cells
        elif header and not cells[0].startswith("---"):
            rows.append(dict(zip(header, cells)))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--a", required=True)
    ap.add_argument("--b", required=True)
    ap.add_argument("--cases", default="--extents 32,66 --res 1024 --frames 12 --bytes 1")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--deadline", type=float, default=400)
    ap.add_argument("--name", default="gpu-compare")
    args = ap.parse_args()
    out = os.environ.get("OUT", "/tmp/cellproj-out")
    os.makedirs(out, exist_ok=True)
    t0 = time.time()
    log = open(os.path.join(out, args.name + ".log"), "w")
    md = [
        f"CUDA backend, bench_gpu, A = {args.a}, B = {args.b}; {args.rounds} rounds of A then B,"
        " each build's fastest median frame (wall) and that run's stage times (ms;"
        " transfer: what the kernels waited for)",
        "",
        "| case | tets | image | A wall | B wall | B / A | A sort | B sort | A composite | B composite"
        " | A transfer | B transfer | A device MiB | B device MiB |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    images = []
    for ci, case in enumerate(c.strip() for c in args.cases.split(";") if c.strip()):
        best = {"A": {}, "B": {}}
        for r in range(args.rounds):
            for name, prog in (("A", args.a), ("B", args.b)):
                left = args.deadline - (time.time() - t0)
                if left < 30:
                    log.write(f"deadline: case {case} cut short\n")
                    break
                cmd = [prog, "--main", "cuda", "--cpu-frames", "0", "--budgets", "0", "--hires", "0"]
                cmd += shlex.split(case)
                if r == 0:
                    img = os.path.join(out, f"{args.name}-case{ci}-{name}.ppm")
                    cmd += ["--image", img]
                try:
                    p = subprocess.run(cmd, capture_output=True, text=True, timeout=left - 20)
                    text = p.stdout
                except subprocess.TimeoutExpired as e:
                    text = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
                # Paths under $OUT as $OUT: the log names no machine's folders.
                shown = " ".join(cmd).replace(out.rstrip("/") + "/", "$OUT/")
                log.write(f"$ {shown}\n{text}\n")
                log.flush()
                for row in table_rows(text):
                    key = (row.get("tets"), row.get("image"))
                    try:
                        wall = float(row["GPU ms (wall)"])
                    except (KeyError, ValueError):
                        continue
                    kept = best[name].get(key)
                    if kept is None or wall < float(kept["GPU ms (wall)"]):
                        best[name][key] = row
        for key in best["A"]:
            a, b = best["A"][key], best["B"].get(key)
            if b is None:
                continue
            ratio = float(b["GPU ms (wall)"]) / float(a["GPU ms (wall)"])
            md.append(
                f"| `{case}` | {key[0]} | {key[1]} | {a['GPU ms (wall)']} | {b['GPU ms (wall)']}"
                f" | {ratio:.3f} | {a['sort']} | {b['sort']} | {a['composite']} | {b['composite']}"
                f" | {a['transfer']} | {b['transfer']} | {a['device MiB']} | {b['device MiB']} |"
            )
        pa, pb = (os.path.join(out, f"{args.name}-case{ci}-{n}.ppm") for n in ("A", "B"))
        if os.path.exists(pa) and os.path.exists(pb):
            same = filecmp.cmp(pa, pb, shallow=False)
            images.append(f"- `{case}`: first images of A and B {'identical' if same else 'DIFFER'}")
    md += [""] + images
    with open(os.path.join(out, args.name + ".md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
