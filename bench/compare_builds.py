# SPDX-License-Identifier: BSD-3-Clause
"""Two builds of vtkCellProjectionMapper side by side: the same scenes, the
same backend and threads, rendered by each build in turn (A B A B ...), each
in a process of its own, so that a change's cost or gain is a ratio from one
run on one machine rather than two runs compared.

  /usr/bin/python3 bench/compare_builds.py --a /tmp/old-build --b build \
      [--scenes wavelet24,wavelet32-far,brain3mm-dense] [--size 512] [--frames 4] [--rounds 3] \
      [--integration exact|N]

Scenes are bench_mappers.py's (its Scene: wavelet<E>, brain<V>mm,
delaunay<N>k, with its variants as suffixes: -ramp, -dense, -eight, -faint,
-opaque, -close, -far), their meshes made or read where it keeps them
(--work-dir, default its own), and rendered with its settings.

Prints a Markdown table: per scene, the median engine time of the rotated
frames (LastEngineTime) of each build, the fastest of the rounds, and B / A.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SITE = "lib/python3/dist-packages"
sys.path.insert(0, str(REPO / "bench"))
from bench_mappers import Scene  # noqa: E402 - after its folder is on the path

WORKER = r'''
import importlib.util, json, sys
import vtk
spec = importlib.util.spec_from_file_location("cellproj_scene", sys.argv[1])
scene = importlib.util.module_from_spec(spec)
spec.loader.exec_module(scene)
path, size, frames, backend = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
st = json.loads(sys.argv[6])
grid = scene.load_grid(path)
scalars = scene.pick_scalars(grid, st.get("array"), False)
prop = scene.make_property(scene.load_colormap(st["colormap"]),
                           scene.parse_opacity(st["opacity"], scalars.range),
                           scalars.range, scene.default_unit_distance(grid))
mapper = scene.make_mapper("cellprojection", scalars, backend)
mapper.SetInputData(grid)
window, renderer = scene.make_render_window((size, size))
renderer.AddVolume(scene.make_volume(mapper, prop))
camera = scene.setup_camera(renderer, st["azimuth"], st["elevation"], 0.0, st["zoom"])
if sys.argv[7] != "exact":
    mapper.SetIntegration(scene.INTEGRATIONS.index("sampled"))
    mapper.SetNumberOfSamples(int(sys.argv[7]))
window.Render()
times = []
for _ in range(frames):
    camera.Azimuth(5.0)
    renderer.ResetCameraClippingRange()
    window.Render()
    times.append(mapper.GetLastEngineTime())
print(json.dumps({"times": times, "records": mapper.GetNumberOfIntersectionRecords(),
                  "tetrahedra": mapper.GetNumberOfTetrahedra()}))
'''


def run(build, path, settings, args):
    env = dict(os.environ, PYTHONPATH=str(Path(build).resolve() / SITE))
    out = subprocess.run(
        ["/usr/bin/python3", "-c", WORKER, str(REPO / "python" / "cellprojection" / "scene.py"),
         str(path), str(args.size), str(args.frames), args.backend, json.dumps(settings),
         args.integration],
        env=env, capture_output=True, text=True, timeout=600, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--a", required=True, help="build tree A (the baseline)")
    p.add_argument("--b", required=True, help="build tree B")
    p.add_argument("--scenes", default="wavelet24,brain3mm")
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--frames", type=int, default=4)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--backend", default="openmp")
    p.add_argument("--integration", default="exact",
                   help="exact, or N for sampled integration with N samples a cell")
    p.add_argument("--work-dir", default="/tmp/cellproj-bench",
                   help="where bench_mappers.py keeps the meshes it makes (default %(default)s)")
    args = p.parse_args()
    rows = ["| scene | tetrahedra | records A | records B | A (s) | B (s) | B / A |",
            "|---|---:|---:|---:|---:|---:|---:|"]
    # Every scene's name checked before anything runs, then its mesh made.
    try:
        scenes = [Scene(name) for name in args.scenes.split(",")]
    except ValueError as exc:
        raise SystemExit(f"compare_builds: {exc}")
    for sc in scenes:
        path, name = sc.prepare(args.work_dir), sc.name
        best = {"a": None, "b": None}
        info = {}
        for _ in range(args.rounds):
            for key in ("a", "b"):
                r = run(getattr(args, key), path, sc.settings, args)
                t = statistics.median(r["times"])
                best[key] = t if best[key] is None else min(best[key], t)
                info[key] = r
        rows.append(f"| {name} {args.size}² | {info['b']['tetrahedra']} | {info['a']['records']} | "
                    f"{info['b']['records']} | {best['a']:.3f} | {best['b']:.3f} | "
                    f"{best['b'] / best['a']:.3f} |")
        print(rows[-1], file=sys.stderr)
    print(f"Backend {args.backend}, integration {args.integration}, "
          f"{args.frames} rotated frames a round, median of each round, "
          f"fastest of {args.rounds} rounds; A = {args.a}, B = {args.b}\n")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
