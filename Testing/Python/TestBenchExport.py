# SPDX-License-Identifier: BSD-3-Clause
"""The scene that cellproj_bench_vtk --export writes for renderers outside
VTK (issue 18's GPU peers) is what they read: bench/gpu/peers/barney_peer.py's
reader accepts it with the counts, tables and cameras the benchmark used, and
scripts/device/scene_transport.py, which packs it for the GPU machine, gives
it back byte for byte. Runs the benchmark on a small wavelet with this
mapper and both VTK peers, so their rows and images are checked too. The
engine's copy of the scene (engine.txt: the colour map's nodes and the
cameras) is what bench_gpu --scene renders, when bench_gpu was built beside
the benchmark: its frames of the scene on the OpenMP backend have the
records of the mapper's.

    TestBenchExport.py CELLPROJ_BENCH_VTK SOURCE_DIR WORK_DIR
"""
import filecmp
import shutil
import subprocess
import sys
from pathlib import Path

EXTENT, SIZE, FRAMES = 3, 48, 2


def main(bench, source, work):
    work = Path(work) / "bench-export"
    shutil.rmtree(work, ignore_errors=True)
    scene_dir = work / "scene"
    scene_dir.mkdir(parents=True)
    run = subprocess.run(
        [bench, "--extent", str(EXTENT), "--size", str(SIZE), "--frames", str(FRAMES),
         "--raycast-frames", "1", "--peer-frames", "1", "--threads", "2", "--backends", "Serial",
         "--peers", "raycast,projected", "--export", str(scene_dir)],
        capture_output=True, text=True, timeout=240)
    print(run.stdout[-3000:], run.stderr[-2000:])
    assert run.returncode == 0, f"cellproj_bench_vtk exited {run.returncode}"
    for row in ("vtkCellProjectionMapper Serial", "vtkUnstructuredGridVolumeRayCastMapper",
                "vtkProjectedTetrahedraMapper"):
        assert f"| {row} |" in run.stdout, f"no row for {row}"
    for image in ("ours.png", "raycast.png", "projected.png"):
        assert (scene_dir / image).is_file(), f"no {image}"

    sys.path.insert(0, str(Path(source) / "bench" / "gpu" / "peers"))
    import barney_peer

    scene = barney_peer.load_scene(str(scene_dir))
    cubes = (2 * EXTENT) ** 3
    assert scene["n_tets"] == 5 * cubes, scene["n_tets"]
    assert scene["n_points"] == (2 * EXTENT + 1) ** 3, scene["n_points"]
    assert (scene["width"], scene["height"]) == (SIZE, SIZE)
    assert len(scene["cameras"]) == 1 + FRAMES, len(scene["cameras"])
    assert scene["rgb"].shape == (256, 3) and scene["opacity"].shape == (256,)
    lo, hi = scene["range"]
    assert 30 < lo < hi < 300, scene["range"]
    # The wavelet's opacity rises from 0 at its minimum (bench_vtk's table).
    assert scene["opacity"][0] < 1e-3 < scene["opacity"][-1] <= 0.2 + 1e-6
    assert abs(scene["points"]).max() == EXTENT

    packed, unpacked = work / "packed", work / "unpacked"
    transport = [sys.executable, str(Path(source) / "scripts" / "device" / "scene_transport.py")]
    subprocess.run(transport + ["pack", str(scene_dir), str(packed)], check=True, timeout=120)
    subprocess.run(transport + ["unpack", str(packed), str(unpacked)], check=True, timeout=120)
    for name in ("points.f32", "scalars.f32", "tets.u32", "scene.json", "engine.txt", "ours.png"):
        assert filecmp.cmp(scene_dir / name, unpacked / name, shallow=False), f"{name} differs"

    words = (scene_dir / "engine.txt").read_text().split()
    assert words[:2] == ["cellproj-scene", "1"], words[:2]
    assert words[2] == "colormap", words[2]
    nodes = int(words[3])
    # The wavelet's colour nodes and its opacity's, at the same scalars.
    assert nodes >= 2, nodes
    values = [float(w) for w in words[7:7 + 5 * nodes]]
    scalars = values[0::5]
    assert scalars == sorted(scalars) and abs(scalars[0] - lo) < 1e-3 * (hi - lo), scalars
    at = 7 + 5 * nodes
    assert words[at] == "cameras" and int(words[at + 1]) == 1 + FRAMES, words[at:at + 2]
    assert len(words) == at + 2 + 12 * (1 + FRAMES), len(words)
    gpu_bench = Path(bench).parent / "bench_gpu"
    if gpu_bench.is_file():
        mapper = next(line for line in run.stdout.splitlines()
                      if line.startswith("| vtkCellProjectionMapper Serial |"))
        records = int(mapper.split("|")[7])
        frames = subprocess.run(
            [str(gpu_bench), "--main", "openmp", "--scene", str(scene_dir), "--res", str(SIZE),
             "--frames", str(FRAMES), "--cpu-frames", "0", "--budgets", "0", "--hires", "0"],
            capture_output=True, text=True, timeout=120)
        print(frames.stdout[-1500:], frames.stderr[-1500:])
        assert frames.returncode == 0, f"bench_gpu --scene exited {frames.returncode}"
        row = next(line for line in frames.stdout.splitlines() if line.startswith("| 0.00M"))
        ours = float(row.split("|")[8]) * 1e6
        assert abs(ours - records) <= 0.01 * records + 1, (ours, records)
    else:
        print(f"no {gpu_bench}: bench_gpu --scene not checked")
    print("PASSED")


if __name__ == "__main__":
    main(*sys.argv[1:4])
