# SPDX-License-Identifier: BSD-3-Clause
"""The scene that cellproj_bench_vtk --export writes for renderers outside
VTK (issue 18's GPU peers) is what they read: bench/gpu/peers/barney_peer.py's
reader accepts it with the counts, tables and cameras the benchmark used, and
scripts/device/scene_transport.py, which packs it for the GPU machine, gives
it back byte for byte. Runs the benchmark on a small wavelet with this
mapper and both VTK peers, so their rows and images are checked too.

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
    for name in ("points.f32", "scalars.f32", "tets.u32", "scene.json", "ours.png"):
        assert filecmp.cmp(scene_dir / name, unpacked / name, shallow=False), f"{name} differs"
    print("PASSED")


if __name__ == "__main__":
    main(*sys.argv[1:4])
