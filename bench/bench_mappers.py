#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark vtkCellProjectionMapper against VTK's unstructured-grid volume mappers.

One run renders the same scenes with

  serial     vtkCellProjectionMapper, Serial backend, exact integration
  openmp     vtkCellProjectionMapper, OpenMP backend, exact integration, --threads
  sampled    the same with sampled integration, 8 samples a cell (not by default)
  raycast    vtkUnstructuredGridVolumeRayCastMapper + vtkUnstructuredGridLinearRayIntegrator,
             --threads, AutoAdjustSampleDistances off, ImageSampleDistance 1
  projected  vtkProjectedTetrahedraMapper
  zsweep     vtkUnstructuredGridVolumeZSweepMapper + vtkUnstructuredGridLinearRayIntegrator

and a reference image per scene and size ("reference": vtkCellProjectionMapper,
Serial backend, exact integration, TerminationOpacity 1.0, one frame).

Every mapper x scene x size job runs in a fresh subprocess, which measures the
first frame (setup included), the median of --frames rotated views after it
(--rotate degrees of azimuth per frame), its peak resident memory and its RSS
after loading the mesh and opening the GL context. Images of the first view
are compared with the reference and with the ray-cast image. Output: a
Markdown report, a JSON file with all raw numbers, plots and image montages in
--results-dir, and bench/RESULTS.md (a copy of the latest report).

Scenes (--scenes, comma separated; --list-scenes):
  wavelet<E>     vtkRTAnalyticSource, extent -E..E, vtkDataSetTriangleFilter
                 (5 tets per voxel: wavelet16 = 164k, wavelet32 = 1.31M, wavelet64 = 10.5M)
  brain<V>mm     MNI152 T1 at V mm (brain3mm = Data/mni152_t1_3mm.vtu, 402k tets;
                 others /tmp/mni152_t1_<V>mm.vtu, made by scripts/make_brain_dataset.py
                 if missing), with python/cellprojection/scene.py's BRAIN_SCENE
  delaunay<N>k   vtkDelaunay3D of N thousand points in the unit ball, denser towards
                 the centre (graded element sizes), smooth scalar field
  <scene>-<variant>[-<variant>...]  the same mesh with settings a user
                 changes first: dense (a 256-node colour map), eight (an
                 8-node one, what dense is compared with), ramp (opacity
                 from the data minimum, nothing skipped), faint / opaque (low /
                 high overall opacity), close / far (camera zoom 2.5 / 0.3);
                 e.g. wavelet32-dense, brain3mm-ramp-close
Generated meshes are cached in --work-dir/meshes.

Time cap (--cap-seconds): the most render time one job may spend. Before a
job starts, its time is predicted from the same mapper's finished jobs on
smaller configurations of the same scene family and variants (time scaled by
sqrt(tets ratio x pixels ratio)); if the prediction exceeds the cap, the job is
skipped. A running job renders no further frames once it has spent the cap
(its median then comes from fewer frames and is flagged); a job still running
at 2 x cap + a loading allowance is killed.

Needs an X display; without DISPLAY the script re-runs itself under
`xvfb-run -a`. Run from the repository root:

  /usr/bin/python3 bench/bench_mappers.py --quick          # < 3 min smoke test
  /usr/bin/python3 bench/bench_mappers.py --sizes 512,1024 --frames 3 \\
      --scenes wavelet16,wavelet32,brain3mm,brain2mm,delaunay100k
  /usr/bin/python3 bench/bench_mappers.py --large          # adds the 10M-tet scenes
  /usr/bin/python3 bench/bench_mappers.py --report-only bench/results/<stem>.json
"""

import argparse
import datetime
import json
import math
import os
import platform
import re
import shlex
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import time
import traceback
from pathlib import Path

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent


def shown_path(path):
    """A path as a report shows it: relative to the repository where it lies
    in it, else its file name alone (a cache of this machine's, such as the
    brains scripts/make_brain_dataset.py writes), never this machine's
    layout."""
    p = Path(str(path))
    try:
        return str(p.resolve().relative_to(REPO))
    except ValueError:
        return f"{p.name} (made by the benchmark)" if p.suffix else p.name


def shown_paths(value):
    """value (a report's JSON data) with every absolute path in it as
    shown_path shows it, for the copy that goes into the repository."""
    if isinstance(value, dict):
        return {k: shown_paths(v) for k, v in value.items()}
    if isinstance(value, list):
        return [shown_paths(v) for v in value]
    if isinstance(value, str) and value.startswith("/") and value.count("/") > 1:
        return shown_path(value)
    return value


SCENE_MODULE = REPO / "python" / "cellprojection" / "scene.py"
DEFAULT_BUILD = REPO / "build"
DEFAULT_WORK = Path("/tmp/cellproj-bench")
DEFAULT_RESULTS = BENCH / "results"

# Order matters: the reference first, then the ray-cast mapper (the baseline
# of the ratios), so that a partial run still has both.
MAPPER_LABELS = {
    "reference": "reference (CellProj Serial, exact, termination 1.0)",
    "serial": "CellProj Serial",
    "openmp": "CellProj OpenMP",
    "sampled": "CellProj OpenMP, sampled (8 a cell)",
    "raycast": "VTK ray-cast",
    "projected": "VTK projected tetrahedra",
    "zsweep": "VTK ZSweep",
}
RUN_ORDER = ("reference", "raycast", "serial", "openmp", "sampled", "projected", "zsweep")
DEFAULT_MAPPERS = ("serial", "openmp", "raycast", "projected", "zsweep")
# Not run unless asked for: the paper's sampled integration, beside the exact.
ALL_MAPPERS = DEFAULT_MAPPERS + ("sampled",)
CELLPROJ_MAPPERS = ("reference", "serial", "openmp", "sampled")
PLOT_STYLE = {"serial": ("tab:blue", "o"), "openmp": ("tab:green", "o"),
              "sampled": ("tab:olive", "D"),
              "raycast": ("tab:red", "s"), "projected": ("tab:purple", "^"),
              "zsweep": ("tab:orange", "v")}

PROFILES = {
    "default": {"scenes": "wavelet16,wavelet24,wavelet32,brain3mm,brain2mm,delaunay100k",
                "sizes": "512,1024,2048", "frames": 5, "cap": 120.0},
    "large": {"scenes": "wavelet16,wavelet24,wavelet32,wavelet48,wavelet64,brain3mm,"
                        "brain2mm,brain1mm,delaunay100k,delaunay200k",
              "sizes": "512,1024,2048", "frames": 5, "cap": 120.0},
    "quick": {"scenes": "wavelet16,brain3mm,delaunay20k", "sizes": "128,256",
              "frames": 2, "cap": 15.0},
}

# Transfer functions and cameras of the generated scenes (the brain uses
# cellproj_scene.BRAIN_SCENE). The colour maps interpolate in RGB with few
# nodes: VTK's linear ray integrator (ray-cast, ZSweep) interpolates colours
# linearly in RGB between nodes whatever the colour space, while
# vtkCellProjectionMapper follows Diverging/Lab/HSV maps exactly, so a
# diverging map would make the ray-cast image differ for a reason that is not
# accuracy; and every node splits the exact integration (a 256-node
# matplotlib map costs several times more per segment in all three
# integrating mappers). The opacity ramps stop well below 1 so that
# the volumes are semi-transparent and every mapper traverses the whole depth;
# the oblique camera avoids the axis-aligned views in which the ray-cast
# mapper's grazing rays leave lines (doc/vtk-peer-mappers.md).
WAVELET_SCENE = {"array": "RTData", "colormap": "Rainbow Desaturated",
                 "opacity": "0%:0,100%:0.2", "azimuth": 30.0, "elevation": 20.0,
                 "zoom": 1.0}
DELAUNAY_SCENE = {"array": "field", "colormap": "Black-Body Radiation",
                  "opacity": "0%:0,40%:0,100%:0.15", "azimuth": 30.0, "elevation": 20.0,
                  "zoom": 1.0}

# Scene variants, as suffixes (wavelet32-dense, brain3mm-ramp-close): the
# settings a user changes first, so that the benchmark is not only scenes
# that suit one mapper. Each is (what it shows, settings it replaces); "ramp"
# replaces the opacity with one ramp from 0 at the data minimum to the
# scene's top opacity, so no interval has zero opacity and nothing is skipped.
VARIANTS = {
    "dense": ("256-node colour map (Viridis (matplotlib))",
              {"colormap": "Viridis (matplotlib)"}),
    "eight": ("8-node colour map (Rainbow Desaturated), what -dense is compared with",
              {"colormap": "Rainbow Desaturated"}),
    "ramp": ("opacity ramp from the data minimum", {}),
    "faint": ("low overall opacity (top 0.03)", {"opacity": "0%:0,100%:0.03"}),
    "opaque": ("high overall opacity (top 1)", {"opacity": "0%:0,100%:1"}),
    "close": ("camera close (zoom 2.5: the volume fills the view)", {"zoom": 2.5}),
    "far": ("camera far (zoom 0.3)", {"zoom": 0.3}),
}

# A job's fields that come from running it (replaced when a retry is kept).
MEASURED = ("status", "reason", "result", "wall_s", "log", "warnings", "others_cores",
            "started", "load_before")

ERROR_LEVELS = 8    # a pixel "differs" if one RGB channel differs by more than this


# --------------------------------------------------------------------------
# Small helpers
# --------------------------------------------------------------------------

def proc_status():
    """VmRSS and VmHWM of this process, in KiB."""
    values = {}
    with open("/proc/self/status") as f:
        for line in f:
            key = line.split(":", 1)[0]
            if key in ("VmRSS", "VmHWM"):
                values[key] = int(line.split()[1])
    return values


def reset_peak_rss():
    """Reset VmHWM to the current RSS (Linux >= 4.0); False if not possible."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def cpu_seconds():
    import resource
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def mib(kib):
    return None if kib is None else kib / 1024.0


def fmt_time(s):
    if s is None:
        return "—"
    if s >= 100:
        return f"{s:.0f}"
    if s >= 10:
        return f"{s:.1f}"
    if s >= 1:
        return f"{s:.2f}"
    return f"{s:.3f}"


def fmt_ratio(r):
    if r is None:
        return "—"
    return f"{r:.2f}" if r < 10 else f"{r:.1f}"


def fmt_mib(v):
    return "—" if v is None else f"{v:.0f}"


def fmt_count(n):
    if n is None:
        return "—"
    if n >= 1e6:
        return f"{n / 1e6:.2f}M"
    if n >= 1e3:
        return f"{n / 1e3:.0f}k"
    return str(n)


def fmt_ns(v):
    return "—" if v is None else f"{v:.0f}"


def ratio(a, b):
    if a is None or b is None or b <= 0:
        return None
    return a / b


# --------------------------------------------------------------------------
# Scenes
# --------------------------------------------------------------------------

class Scene:
    """A named benchmark scene: mesh source, scalar array, transfer functions, camera."""

    def __init__(self, name):
        base, *variants = name.split("-")
        self.variants = "-".join(variants)
        self._base(base)
        self.mesh_name = self.name
        for v in variants:
            if v not in VARIANTS:
                raise ValueError(f"unknown scene variant '{v}' in '{name}' (expected "
                                 f"{', '.join(VARIANTS)})")
            what, settings = VARIANTS[v]
            self.settings.update(settings)
            if v == "ramp":
                top = self.settings["opacity"].split(",")[-1].split(":")[1]
                self.settings["opacity"] = f"0%:0,100%:{top}"
            self.name += f"-{v}"
            self.label += f", {v}"

    def _base(self, name):
        self.name = name
        m = re.fullmatch(r"wavelet(\d+)", name)
        if m:
            self.family, self.param = "wavelet", int(m.group(1))
            self.settings = dict(WAVELET_SCENE)
            self.label = f"wavelet ±{self.param}"
            return
        m = re.fullmatch(r"brain(\d+(?:\.\d+)?)(?:mm)?", name)
        if m:
            self.family, self.param = "brain", float(m.group(1))
            import_scene_module()
            import cellproj_scene as scene
            self.settings = {"array": "T1", **scene.BRAIN_SCENE}
            self.name = f"brain{self.param:g}mm"
            self.label = f"brain {self.param:g} mm"
            return
        m = re.fullmatch(r"delaunay(\d+)(k?)", name)
        if m:
            self.family = "delaunay"
            self.param = int(m.group(1)) * (1000 if m.group(2) else 1)
            self.settings = dict(DELAUNAY_SCENE)
            self.name = f"delaunay{self.param // 1000}k" if self.param % 1000 == 0 \
                else f"delaunay{self.param}"
            self.label = f"Delaunay {fmt_count(self.param)} pts"
            return
        raise ValueError(f"unknown scene '{name}' (expected wavelet<E>, brain<V>mm, "
                         f"delaunay<N>k)")

    def mesh_path(self, work):
        if self.family == "brain":
            if self.param == 3.0:
                return REPO / "Data" / "mni152_t1_3mm.vtu"
            return Path(f"/tmp/mni152_t1_{self.param:g}mm.vtu")
        return Path(work) / "meshes" / f"{self.mesh_name}.vtu"

    def prepare(self, work):
        """Make sure the mesh file exists; return its path."""
        path = self.mesh_path(work)
        if path.is_file():
            return path
        path.parent.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        print(f"[prepare] {self.mesh_name}: writing {path} ...", flush=True)
        if self.family == "brain":
            subprocess.run([sys.executable, str(REPO / "scripts" / "make_brain_dataset.py"),
                            "--voxel", f"{self.param:g}", "--out", str(path)], check=True)
        else:
            grid = make_wavelet(self.param) if self.family == "wavelet" \
                else make_delaunay(self.param)
            write_vtu(grid, path)
        print(f"[prepare] {self.mesh_name}: done in {time.perf_counter() - t0:.1f} s", flush=True)
        return path


def import_scene_module():
    """The checkout's scene module as cellproj_scene (read from the source
    tree, so that a build without the Python package can still be measured)."""
    if "cellproj_scene" not in sys.modules:
        import importlib.util
        spec = importlib.util.spec_from_file_location("cellproj_scene", SCENE_MODULE)
        module = importlib.util.module_from_spec(spec)
        sys.modules["cellproj_scene"] = module
        spec.loader.exec_module(module)


def make_wavelet(extent):
    import vtk
    src = vtk.vtkRTAnalyticSource()
    src.SetWholeExtent(-extent, extent, -extent, extent, -extent, extent)
    tets = vtk.vtkDataSetTriangleFilter()
    tets.SetInputConnection(src.GetOutputPort())
    tets.TetrahedraOnlyOn()
    tets.Update()
    return tets.GetOutput()


def make_delaunay(npoints, seed=1):
    """vtkDelaunay3D of npoints in the unit ball: 80 % with radius u^1.5 (point
    density ~ r^-2.3, so element sizes shrink towards the centre), 17 % uniform
    in the ball, 3 % on the sphere (a round hull). Scalar 'field': a smooth
    radial wave times a Gaussian plus a low-frequency product of sines."""
    import numpy as np
    import vtk
    from vtk.util import numpy_support as ns
    rng = np.random.default_rng(seed)
    n_graded, n_uniform = int(npoints * 0.80), int(npoints * 0.17)
    n_surface = npoints - n_graded - n_uniform

    def directions(k):
        v = rng.normal(size=(k, 3))
        return v / np.linalg.norm(v, axis=1)[:, None]

    pts = np.vstack([directions(n_graded) * (rng.random(n_graded) ** 1.5)[:, None],
                     directions(n_uniform) * (rng.random(n_uniform) ** (1 / 3))[:, None],
                     directions(n_surface)])
    points = vtk.vtkPoints()
    points.SetData(ns.numpy_to_vtk(np.ascontiguousarray(pts, dtype=np.float64), deep=1))
    poly = vtk.vtkPolyData()
    poly.SetPoints(points)
    delaunay = vtk.vtkDelaunay3D()
    delaunay.SetInputData(poly)
    delaunay.Update()
    grid = vtk.vtkUnstructuredGrid()
    grid.ShallowCopy(delaunay.GetOutput())
    x, y, z = (pts[:, i] for i in range(3))
    r = np.sqrt(x * x + y * y + z * z)
    field = np.cos(9.0 * r) * np.exp(-2.5 * r * r) + 0.35 * np.sin(3 * x + 0.5) \
        * np.sin(2.5 * y) * np.cos(2 * z)
    array = ns.numpy_to_vtk(field.astype(np.float32), deep=1)
    array.SetName("field")
    grid.GetPointData().SetScalars(array)
    return grid


def write_vtu(grid, path):
    import vtk
    tmp = Path(str(path) + ".part")
    writer = vtk.vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(tmp))
    writer.SetInputData(grid)
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    writer.SetCompressorTypeToZLib()
    if not writer.Write():
        raise RuntimeError(f"cannot write {tmp}")
    tmp.replace(path)


def vtu_counts(path):
    """(points, cells) from a .vtu header without reading the data."""
    with open(path, "rb") as f:
        head = f.read(65536).decode("latin-1")
    m = re.search(r'NumberOfPoints="(\d+)"\s+NumberOfCells="(\d+)"', head)
    return (int(m.group(1)), int(m.group(2))) if m else (None, None)


# --------------------------------------------------------------------------
# Worker: one mapper x scene x size in its own process
# --------------------------------------------------------------------------

def make_bench_mapper(scene, name, scalars, threads):
    if name in CELLPROJ_MAPPERS:
        backend = "openmp" if name in ("openmp", "sampled") else "serial"
        mapper = scene.make_mapper("cellprojection", scalars, backend,
                                   "sampled" if name == "sampled" else "exact",
                                   samples=8 if name == "sampled" else None,
                                   threads=threads if backend == "openmp" else None)
        mapper.AutoAdjustSampleDistancesOff()
        mapper.SetImageSampleDistance(1.0)
        if name == "reference":
            mapper.SetTerminationOpacity(1.0)
        return mapper
    return scene.make_mapper(name, scalars, threads=threads if name == "raycast" else None)


def gl_renderer(window):
    try:
        for line in window.ReportCapabilities().splitlines():
            if "OpenGL renderer string" in line:
                return line.split(":", 1)[1].strip()
    except Exception:  # noqa: BLE001 - informational only
        pass
    return None


def timed_render(window):
    start = time.perf_counter()
    window.Render()
    window.WaitForCompletion()
    return time.perf_counter() - start


def worker(spec_path):
    spec = json.loads(Path(spec_path).read_text())
    result = {"ok": False}
    try:
        import_scene_module()
        import cellproj_scene as scene
        t0 = time.perf_counter()
        grid = scene.load_grid(spec["mesh"])
        result["load_s"] = time.perf_counter() - t0
        result["tets"] = grid.GetNumberOfCells()
        result["points"] = grid.GetNumberOfPoints()
        st = spec["settings"]
        scalars = scene.pick_scalars(grid, st.get("array"))
        unit = scene.default_unit_distance(grid)
        prop = scene.make_property(scene.load_colormap(st["colormap"]),
                                   scene.parse_opacity(st["opacity"], scalars.range),
                                   scalars.range, unit)
        mapper = make_bench_mapper(scene, spec["mapper"], scalars, spec["threads"])
        if spec["mapper"] in CELLPROJ_MAPPERS:
            result["module_file"] = sys.modules[type(mapper).__module__].__file__
        mapper.SetInputData(grid)
        size = spec["size"]
        window, renderer = scene.make_render_window((size, size))
        window.Render()                       # open the GL context before the baseline
        result["gl_renderer"] = gl_renderer(window)
        status = proc_status()
        result["rss_load_kib"], result["hwm_load_kib"] = status["VmRSS"], status["VmHWM"]
        result["hwm_reset"] = reset_peak_rss()

        renderer.AddVolume(scene.make_volume(mapper, prop))
        camera = scene.setup_camera(renderer, st["azimuth"], st["elevation"], 0.0, st["zoom"])
        cpu0, wall0 = cpu_seconds(), time.perf_counter()
        first = timed_render(window)
        result["first_s"] = first
        peak0 = proc_status()["VmHWM"]
        if hasattr(mapper, "GetLastBackendUsed"):
            result["backend_used"] = mapper.GetLastBackendUsed()
            result["records"] = mapper.GetNumberOfIntersectionRecords()
            result["internal_first_s"] = mapper.GetLastRenderTime()
        scene.save_png(window, spec["image"])
        result["image"] = spec["image"]
        if result["hwm_reset"]:
            reset_peak_rss()

        rotated, internal = [], []
        spent = first
        for _ in range(spec["frames"]):
            if spent > spec["cap"]:
                break
            camera.Azimuth(spec["rotate"])
            renderer.ResetCameraClippingRange()
            t = timed_render(window)
            rotated.append(t)
            spent += t
            if hasattr(mapper, "GetLastRenderTime"):
                internal.append(mapper.GetLastRenderTime())
        result["cpu_render_s"] = cpu_seconds() - cpu0
        result["wall_render_s"] = time.perf_counter() - wall0
        result["rotated_s"] = rotated
        result["rotated_median_s"] = statistics.median(rotated) if rotated else None
        result["capped"] = len(rotated) < spec["frames"]
        if internal:
            result["internal_rotated_median_s"] = statistics.median(internal)
        peak = max(peak0, proc_status()["VmHWM"])
        result["peak_render_kib"] = peak
        result["peak_total_kib"] = max(peak, result["hwm_load_kib"])
        result["ok"] = True
    except Exception:  # noqa: BLE001 - reported to the parent
        result["error"] = traceback.format_exc()
    Path(spec["result"]).write_text(json.dumps(result, indent=1))
    return 0 if result["ok"] else 1


# --------------------------------------------------------------------------
# Parent: plan, run, compare, report
# --------------------------------------------------------------------------

def machine_info(threads):
    info = {"host": socket.gethostname(), "nproc": os.cpu_count(),
            "affinity": len(os.sched_getaffinity(0)), "threads": threads,
            "kernel": platform.release(), "python": platform.python_version()}
    try:
        cpuinfo = Path("/proc/cpuinfo").read_text()
        m = re.search(r"^model name\s*:\s*(.+)$", cpuinfo, re.M)
        info["cpu"] = m.group(1).strip() if m else platform.processor()
        flags = re.search(r"^flags\s*:\s*(.+)$", cpuinfo, re.M)
        if flags:
            info["simd"] = " ".join(f for f in ("sse4_2", "avx", "avx2", "avx512f", "fma")
                                    if f in flags.group(1).split())
        m = re.search(r"^MemTotal:\s+(\d+)", Path("/proc/meminfo").read_text(), re.M)
        info["mem_gib"] = round(int(m.group(1)) / 2 ** 20, 1)
    except OSError:
        pass
    import vtk
    import numpy
    info["vtk"] = vtk.vtkVersion.GetVTKVersion()
    info["numpy"] = numpy.__version__

    def git(*cmd):
        try:
            return subprocess.run(["git", "-C", str(REPO), *cmd], capture_output=True,
                                  text=True, timeout=20).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    info["git_commit"] = git("rev-parse", "--short", "HEAD")
    info["git_dirty"] = bool(git("status", "--porcelain", "--untracked-files=no"))
    return info


def module_files(build):
    """The files that make up the Python module of a build tree: the extension
    module(s) and lib/libvtkCellProjectionMapper.so* (found through the
    module's RUNPATH $ORIGIN/../../../)."""
    lib = Path(build) / "lib"
    package = lib / "python3" / "dist-packages" / "cellprojection"
    files = sorted(package.glob("*")) if package.is_dir() else []
    return [f for f in files if f.is_file()] + sorted(lib.glob("libvtkCellProjectionMapper.so*"))


def file_stamp(files):
    return [(str(f), f.lstat().st_size, f.lstat().st_mtime_ns) for f in files]


def build_info(build, files):
    import hashlib
    info = {"build": str(build)}
    cache = Path(build) / "CMakeCache.txt"
    if cache.is_file():
        m = re.search(r"^CMAKE_BUILD_TYPE:STRING=(.*)$", cache.read_text(), re.M)
        info["build_type"] = m.group(1) if m else ""
    libs = [f for f in files if f.suffix == ".so" or ".so." in f.name]
    real = [f for f in libs if not f.is_symlink()]
    if real:
        newest = max(f.stat().st_mtime for f in real)
        info["module_mtime"] = datetime.datetime.fromtimestamp(newest).isoformat(
            timespec="seconds")
        digest = hashlib.sha256()
        for f in real:
            digest.update(f.read_bytes())
        info["module_sha256"] = digest.hexdigest()[:12]
    return info


def snapshot_module(build, dest, wait_s=300):
    """Copy the build's Python module into dest (same layout, so its RUNPATH
    finds the copied library) so that a rebuild of the shared build tree during
    the run cannot change the code under test. Waits (up to wait_s) while the
    files change or the engine library is newer than the mapper library (a
    build in progress). Returns (module directory for PYTHONPATH, warning)."""
    build = Path(build)
    lib = build / "lib"
    engine = lib / "libCellProjectionEngine.a"
    deadline = time.monotonic() + wait_s
    warning = None
    while True:
        files = module_files(build)
        before = file_stamp(files)
        mapper_libs = [f for f in files if f.name.startswith("libvtkCellProjectionMapper.so")
                       and not f.is_symlink()]
        stale = (engine.is_file() and mapper_libs
                 and engine.stat().st_mtime > max(f.stat().st_mtime for f in mapper_libs) + 1)
        time.sleep(2)
        if file_stamp(module_files(build)) == before and not stale:
            break
        if time.monotonic() > deadline:
            warning = ("the build tree was changing (or its engine library is newer than the "
                       "mapper library) when the module was copied")
            break
        print("[snapshot] the build tree is changing (a build in progress?); waiting ...",
              flush=True)
        time.sleep(10)
    for f in files:
        target = dest / f.relative_to(build)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(f, target, follow_symlinks=False)
    if file_stamp(module_files(build)) != before:
        warning = "the build tree changed while the module was being copied"
    return dest / "lib" / "python3" / "dist-packages", files, warning


def cpu_busy_seconds():
    """CPU seconds all processes on the machine have used (from /proc/stat)."""
    try:
        with open("/proc/stat") as f:
            fields = [int(v) for v in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    user, nice, system, idle, iowait, irq, softirq, steal = fields
    return (user + nice + system + irq + softirq) / os.sysconf("SC_CLK_TCK")


def wait_child(proc, timeout):
    """Wait for proc; kill its process group after timeout seconds. Returns
    (exit code or None if killed, its resource usage or None)."""
    deadline = time.monotonic() + timeout
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid == proc.pid:
            proc.returncode = os.waitstatus_to_exitcode(status)
            return proc.returncode, usage
        if time.monotonic() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            os.wait4(proc.pid, 0)
            proc.returncode = -signal.SIGKILL
            return None, None
        time.sleep(0.1)


def loadavg():
    try:
        return os.getloadavg()[0]
    except OSError:
        return None


class Runner:
    def __init__(self, args, run_dir, env):
        self.args, self.run_dir, self.env = args, run_dir, env
        self.jobs = []

    def predict(self, job):
        """Predicted render time of job (first + frames), from the same mapper's
        finished jobs of the same scene family and variants that are no larger
        in tets and pixels; inf if one of those was killed; None without data.
        Variants stay apart: a dense colour map costs the ray-cast mapper 30x,
        which says nothing of the same mesh's other variants."""
        best = None
        for done in self.jobs:
            if done["mapper"] != job["mapper"] or done["family"] != job["family"] \
                    or done.get("variants", "") != job.get("variants", ""):
                continue
            if done["tets_est"] > job["tets_est"] or done["size"] > job["size"]:
                continue
            if done["status"] == "timeout" or (done["status"] == "skipped"
                                               and math.isinf(done.get("predicted_s") or 0)):
                return math.inf
            if done["status"] != "ok":
                continue
            r = done["result"]
            scale = math.sqrt(job["tets_est"] / done["tets_est"]
                              * (job["size"] / done["size"]) ** 2)
            rot = r.get("rotated_median_s") or r["first_s"]
            est = scale * (r["first_s"] + job["frames"] * rot)
            best = est if best is None else max(best, est)
        return best

    def run(self, job):
        args = self.args
        job["load_before"] = loadavg()
        job["started"] = datetime.datetime.now().isoformat(timespec="seconds")
        predicted = self.predict(job)
        job["predicted_s"] = predicted
        tag = f"{job['scene']}-{job['size']}-{job['mapper']}"
        if predicted is not None and predicted > args.cap_seconds:
            job["status"] = "skipped"
            job["reason"] = ("a smaller job hit the time limit" if math.isinf(predicted)
                             else f"predicted {predicted:.0f} s > cap {args.cap_seconds:g} s")
            print(f"[skip] {tag}: {job['reason']}", flush=True)
            self.jobs.append(job)
            return job
        self.execute(job, tag)
        self.jobs.append(job)
        self.print_job(job, tag)
        self.save()
        return job

    def retry_busy(self, threshold, passes):
        """Re-run the finished jobs during which other processes kept more than
        threshold cores busy; keep the attempt with less contention."""
        for n in range(1, passes + 1):
            busy = [j for j in self.jobs if j["status"] == "ok"
                    and (j.get("others_cores") or 0) > threshold]
            if not busy:
                return
            print(f"[retry] pass {n}: {len(busy)} jobs ran while other processes kept more "
                  f"than {threshold:g} cores busy", flush=True)
            for job in busy:
                better = self.attempt_again(
                    job, f"retry{n}", lambda t, j: (t.get("others_cores") or 0)
                    < (j.get("others_cores") or 0))
                job["retried"] = job.get("retried", 0) + 1
                print(f"        kept the {'retry' if better else 'first attempt'} (others "
                      f"{fmt_load(job)} cores)", flush=True)

    def attempt_again(self, job, suffix, better_than):
        """Run job once more; keep the new attempt's measurements when it
        succeeded and better_than(trial, job) says so (the other attempt goes
        to job["attempts"]). Returns whether the new attempt was kept."""
        tag = f"{job['scene']}-{job['size']}-{job['mapper']}"
        trial = {k: v for k, v in job.items() if k not in MEASURED and k != "attempts"}
        trial["load_before"] = loadavg()
        trial["started"] = datetime.datetime.now().isoformat(timespec="seconds")
        self.execute(trial, f"{tag}-{suffix}")
        better = trial["status"] == "ok" and better_than(trial, job)
        old = {k: job.get(k) for k in MEASURED}
        new = {k: trial.get(k) for k in MEASURED}
        job.setdefault("attempts", []).append(old if better else new)
        if better:
            job.update(new)
        self.print_job(trial, f"{tag}-{suffix}")
        self.save()
        return better

    def repeat_all(self, rounds, mappers=None):
        """Run every finished job rounds more times, round by round in the
        original order (so each mapper's attempts are spread over the run, as
        the host's load changes), and keep each job's fastest attempt (the
        smallest rotated median): the noise of a shared host only ever adds
        time, so the fastest of several attempts is the best estimate, and
        every mapper gets the same number of them."""
        def time_of(j):
            r = j.get("result") or {}
            return r.get("rotated_median_s") or r.get("first_s") or math.inf

        for n in range(1, rounds + 1):
            print(f"[repeat] round {n} of {rounds}", flush=True)
            for job in [j for j in self.jobs if j["status"] == "ok"
                        and (not mappers or j["mapper"] in mappers)]:
                self.attempt_again(job, f"repeat{n}", lambda t, j: time_of(t) < time_of(j))
                job["repeats"] = job.get("repeats", 0) + 1

    def execute(self, job, tag):
        """Run one job's worker subprocess; fill in the job's measured fields."""
        args = self.args
        spec = {"mesh": job["mesh"], "settings": job["settings"], "mapper": job["mapper"],
                "size": job["size"], "frames": job["frames"], "rotate": args.rotate,
                "cap": args.cap_seconds, "threads": args.threads,
                "image": str(self.run_dir / "images" / f"{tag}.png"),
                "result": str(self.run_dir / "jobs" / f"{tag}.json")}
        spec_path = self.run_dir / "jobs" / f"{tag}.spec.json"
        spec_path.write_text(json.dumps(spec, indent=1))
        log_path = self.run_dir / "logs" / f"{tag}.log"
        timeout = 2 * args.cap_seconds + 60 + 20 * job["tets_est"] / 1e6
        start = time.perf_counter()
        with open(log_path, "w") as log:
            proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--worker",
                                     str(spec_path)], stdout=log, stderr=subprocess.STDOUT,
                                    env=self.env, start_new_session=True)
            busy0 = cpu_busy_seconds()
            rc, usage = wait_child(proc, timeout)
        job["wall_s"] = time.perf_counter() - start
        if busy0 is not None and usage is not None and job["wall_s"] > 0:
            # cores kept busy by everything else on the machine during the job
            others = cpu_busy_seconds() - busy0 - (usage.ru_utime + usage.ru_stime)
            job["others_cores"] = max(0.0, others / job["wall_s"])
        job["log"] = str(log_path)
        log_text = log_path.read_text(errors="replace")
        job["warnings"] = [line.strip() for line in log_text.splitlines()
                           if re.search(r"\b(Warning|ERROR|Error)\b", line)][:5]
        result_path = Path(spec["result"])
        result = json.loads(result_path.read_text()) if result_path.is_file() else {}
        job["result"] = result
        if rc is None:
            job["status"], job["reason"] = "timeout", f"killed after {timeout:.0f} s"
        elif not result.get("ok"):
            job["status"] = "failed"
            err = result.get("error") or log_text[-2000:] or f"exit code {rc}"
            job["reason"] = err.strip().splitlines()[-1][:200]
        else:
            job["status"] = "ok"
            if result.get("capped"):
                job["reason"] = (f"cap: {len(result['rotated_s'])} of {job['frames']} "
                                 f"rotated frames")
            backend = result.get("backend_used")
            want = {"serial": "Serial", "reference": "Serial", "openmp": "OpenMP",
                    "sampled": "OpenMP"}.get(
                job["mapper"])
            if want and backend and backend != want:
                job["reason"] = f"ran on backend {backend}, not {want}"

    def print_job(self, job, tag):
        r = job["result"]
        if job["status"] != "ok":
            print(f"[{job['status']}] {tag}: {job.get('reason', '')}", flush=True)
            return
        print(f"[ok] {tag}: first {fmt_time(r['first_s'])} s, rotated median "
              f"{fmt_time(r.get('rotated_median_s'))} s, peak {fmt_mib(mib(r['peak_total_kib']))}"
              f" MiB (load {fmt_mib(mib(r['rss_load_kib']))}), others {fmt_load(job)} cores"
              + (f"  [{job['reason']}]" if job.get("reason") else ""),
              flush=True)

    def save(self):
        data = {"meta": self.meta, "jobs": self.jobs}
        (self.run_dir / "raw.json").write_text(json.dumps(data, indent=1))


# --------------------------------------------------------------------------
# Images
# --------------------------------------------------------------------------

def read_png(path):
    import vtk
    from vtk.util import numpy_support as ns
    reader = vtk.vtkPNGReader()
    reader.SetFileName(str(path))
    reader.Update()
    img = reader.GetOutput()
    w, h, _ = img.GetDimensions()
    arr = ns.vtk_to_numpy(img.GetPointData().GetScalars())
    return arr.reshape(h, w, -1)[:, :, :3]        # bottom row first, as VTK stores it


def image_diff(a, b):
    """Mean and max |a-b| over RGB (0..255), the fraction of pixels where a
    channel differs by more than ERROR_LEVELS, and the same fraction when b
    may be shifted by up to one pixel (as VTK's image comparison allows)."""
    import numpy as np
    a16, b16 = a.astype(np.int16), b.astype(np.int16)
    d = np.abs(a16 - b16)
    h, w = a.shape[:2]
    pad = np.pad(b16, ((1, 1), (1, 1), (0, 0)), mode="edge")
    best = None
    for dy in range(3):
        for dx in range(3):
            m = np.abs(a16 - pad[dy:dy + h, dx:dx + w]).max(axis=2)
            best = m if best is None else np.minimum(best, m)
    return {"mean": float(d.mean()), "max": int(d.max()),
            "frac": float((d.max(axis=2) > ERROR_LEVELS).mean()),
            "frac_shift": float((best > ERROR_LEVELS).mean())}


def compare_images(jobs):
    """Add err_ref / err_raycast to each job with an image."""
    by_key = {(j["scene"], j["size"], j["mapper"]): j for j in jobs}
    cache = {}

    def image(job):
        path = job.get("result", {}).get("image")
        if job.get("status") != "ok" or not path or not Path(path).is_file():
            return None
        if path not in cache:
            cache[path] = read_png(path)
        return cache[path]

    for job in jobs:
        a = image(job)
        if a is None:
            continue
        for other, key in (("reference", "err_ref"), ("raycast", "err_raycast")):
            ref = by_key.get((job["scene"], job["size"], other))
            b = image(ref) if ref else None
            if b is not None and b.shape == a.shape and ref is not job:
                job[key] = image_diff(a, b)
        if job["mapper"] == "reference":
            job["coverage"] = float((a.max(axis=2) > 2).mean())


# --------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------

def index_jobs(jobs):
    return {(j["scene"], j["size"], j["mapper"]): j for j in jobs}


def res(job, key):
    if not job or job.get("status") != "ok":
        return None
    return job["result"].get(key)


def core_ns_per_record(job):
    """Nanoseconds of one core an intersection record: the rotated median
    times the cores the job kept busy (CPU / wall), over the first frame's
    records (the rotated frames' differ by a few per cent)."""
    t, n = res(job, "rotated_median_s"), res(job, "records")
    cores = ratio(res(job, "cpu_render_s"), res(job, "wall_render_s"))
    return None if not t or not n or cores is None else 1e9 * t * cores / n


def mapper_delta_kib(job):
    peak, base = res(job, "peak_render_kib"), res(job, "rss_load_kib")
    return None if peak is None or base is None else peak - base


def configs(jobs):
    """(scene, size) pairs in run order, with their scene label and tets."""
    seen = {}
    for j in jobs:
        key = (j["scene"], j["size"])
        if key not in seen:
            seen[key] = j
    return list(seen.values())


def tets_of(jobs, scene):
    for j in jobs:
        if j["scene"] == scene and res(j, "tets"):
            return res(j, "tets")
    for j in jobs:
        if j["scene"] == scene:
            return j["tets_est"]
    return None


def status_note(job):
    if job is None:
        return "not run"
    if job["status"] == "ok":
        return job.get("reason", "")
    return f"{job['status']}: {job.get('reason', '')}"


def err_cell(err, shift=False):
    if not err:
        return "—"
    frac = err["frac_shift"] if shift else err["frac"]
    return f"{err['mean']:.2f} / {err['max']} / {100 * frac:.2f}%"


def mean_frac(err):
    return "—" if not err else f"{err['mean']:.2f} / {100 * err['frac']:.2f}%"


def shift_pct(err):
    return "—" if not err else f"{100 * err['frac_shift']:.2f}%"


def fmt_load(job):
    return "—" if not job or job.get("others_cores") is None else f"{job['others_cores']:.2f}"


def markdown_report(data, link_prefix="", readme="../README.md"):
    meta, jobs = data["meta"], data["jobs"]
    idx = index_jobs(jobs)
    mappers = [m for m in ALL_MAPPERS if m in meta["mappers"]]
    m_info, b_info = meta["machine"], meta["build"]
    gl = next((res(j, "gl_renderer") for j in jobs if res(j, "gl_renderer")), "?")
    out = []
    w = out.append
    w(f"# Volume mapper benchmark — {meta['date']} on {m_info['host']}")
    w("")
    if meta.get("note"):
        w(f"> **Note:** {meta['note']}")
        w("")
    w(f"- Command: `{meta['command']}`")
    w(f"- Machine: {m_info.get('cpu', '?')}, nproc {m_info['nproc']} (affinity "
      f"{m_info['affinity']}), {m_info.get('mem_gib', '?')} GiB, SIMD {m_info.get('simd', '?')},"
      f" Linux {m_info['kernel']}; 1-min load average {meta['load_start']:.2f} at the start, "
      f"{meta.get('load_end', float('nan')):.2f} at the end")
    w(f"- Software: VTK {m_info['vtk']}, Python {m_info['python']}, numpy {m_info['numpy']}, "
      f"OpenGL renderer `{gl}` (projected tetrahedra rasterize on it; the ray-cast and "
      f"cell-projection images are drawn through it as textures)")
    end = meta.get("git_commit_end")
    w(f"- Code: git HEAD {m_info['git_commit']} at the start"
      + (f", {end} at the end" if end and end != m_info["git_commit"] else "")
      + f"{' (working tree with uncommitted changes)' if m_info['git_dirty'] else ''};"
      f" module from build `{shown_path(b_info['build'])}` ({b_info.get('build_type', '?')}, built "
      f"{b_info.get('module_mtime', '?')}, sha256 {b_info.get('module_sha256', '?')}"
      + ("; copied at the start, so rebuilds during the run do not affect it)"
         if b_info.get("snapshot") else ")"))
    if b_info.get("warning"):
        w(f"- **Warning:** {b_info['warning']}")
    w(f"- Settings: {meta['frames']} rotated frames of {meta['rotate']:g}° azimuth after the "
      f"first; threads {meta['threads']} (OpenMP and ray-cast); time cap {meta['cap']:g} s per "
      f"job; started {meta['started']}, took {meta.get('duration_s', 0) / 60:.1f} min"
      + (f"; every {', '.join(meta['repeat_mappers']) if meta.get('repeat_mappers') else ''} job "
         f"run {meta['repeat']} times in {meta['repeat']} rounds over all jobs, the fastest "
         f"attempt of each kept (the same for each of those mappers)"
         if (meta.get("repeat") or 1) > 1 else ""))
    others = [j["others_cores"] for j in jobs if j.get("others_cores") is not None]
    if others:
        thr = 0.3 if meta.get("retry_busy") is None else meta["retry_busy"]
        busy = sum(o > thr for o in others)
        w(f"- Other processes: during {busy} of {len(others)} jobs other processes kept more "
          f"than {thr:g} cores busy (mean {statistics.mean(others):.2f}, max {max(others):.2f} "
          f"cores of {m_info['nproc']}; the `others` column"
          + (f"; {sum(1 for j in jobs if j.get('retried'))} jobs above "
             f"{meta['retry_busy']:g} cores were re-run at the end and the less contended "
             f"attempt kept" if meta.get("retry_busy") is not None else "") + ")" + (
              " — **times include contention; compare ratios within this run**"
              if busy else ""))
    w("")
    w("Ratios are `time(other) / time(mapper)`: above 1 means the mapper is faster. "
      "Times are wall-clock seconds of `vtkRenderWindow::Render()` + `WaitForCompletion()`. "
      f"See [bench/README.md]({readme}) for every column.")
    w("")

    # Key ratios -----------------------------------------------------------
    sampled = "sampled" in meta["mappers"]
    w("## Key ratios (CellProj OpenMP)")
    w("")
    w("| scene | tets | size | ray-cast / OpenMP, rotated | ray-cast / OpenMP, first | "
      "Serial / OpenMP, rotated | OpenMP first / rotated | OpenMP mem / ray-cast mem | "
      "OpenMP vs ref: mean / >8 | ray-cast vs ref: mean / >8 | OpenMP ns / record (one core) |"
      + (" sampled / exact, rotated |" if sampled else ""))
    w("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|" + ("---:|" if sampled else ""))
    for c in configs(jobs):
        s, z = c["scene"], c["size"]
        omp, rc, ser = idx.get((s, z, "openmp")), idx.get((s, z, "raycast")), \
            idx.get((s, z, "serial"))
        smp = idx.get((s, z, "sampled"))
        extra = (f" {fmt_ratio(ratio(res(smp, 'rotated_median_s'), res(omp, 'rotated_median_s')))} |"
                 if sampled else "")
        e_omp, e_rc = (omp or {}).get("err_ref"), (rc or {}).get("err_ref")
        w(f"| {c['label']} | {fmt_count(tets_of(jobs, s))} | {z} "
          f"| {fmt_ratio(ratio(res(rc, 'rotated_median_s'), res(omp, 'rotated_median_s')))} "
          f"| {fmt_ratio(ratio(res(rc, 'first_s'), res(omp, 'first_s')))} "
          f"| {fmt_ratio(ratio(res(ser, 'rotated_median_s'), res(omp, 'rotated_median_s')))} "
          f"| {fmt_ratio(ratio(res(omp, 'first_s'), res(omp, 'rotated_median_s')))} "
          f"| {fmt_ratio(ratio(mapper_delta_kib(omp), mapper_delta_kib(rc)))} "
          f"| {mean_frac(e_omp)} | {mean_frac(e_rc)} | {fmt_ns(core_ns_per_record(omp))} |"
          + extra)
    w("")

    # Times ----------------------------------------------------------------
    w("## Times")
    w("")
    w("| scene | tets | size | mapper | first (s) | rotated median (s) | frames | "
      "ray-cast / mapper, first | ray-cast / mapper, rotated | Serial / mapper, rotated | "
      "first / rotated | CPU / wall | others | notes |")
    w("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for c in configs(jobs):
        s, z = c["scene"], c["size"]
        rc, ser = idx.get((s, z, "raycast")), idx.get((s, z, "serial"))
        for m in mappers:
            j = idx.get((s, z, m))
            cpu_wall = ratio(res(j, "cpu_render_s"), res(j, "wall_render_s"))
            frames = res(j, "rotated_s")
            note = status_note(j)
            if j and j.get("retried"):
                note = (note + "; " if note else "") + f"retried ×{j['retried']}"
            if res(j, "records"):
                note = (note + "; " if note else "") + \
                    f"{fmt_count(res(j, 'records'))} records"
            w(f"| {c['label']} | {fmt_count(tets_of(jobs, s))} | {z} | {MAPPER_LABELS[m]} "
              f"| {fmt_time(res(j, 'first_s'))} | {fmt_time(res(j, 'rotated_median_s'))} "
              f"| {'—' if frames is None else len(frames)} "
              f"| {fmt_ratio(ratio(res(rc, 'first_s'), res(j, 'first_s')))} "
              f"| {fmt_ratio(ratio(res(rc, 'rotated_median_s'), res(j, 'rotated_median_s')))} "
              f"| {fmt_ratio(ratio(res(ser, 'rotated_median_s'), res(j, 'rotated_median_s')))} "
              f"| {fmt_ratio(ratio(res(j, 'first_s'), res(j, 'rotated_median_s')))} "
              f"| {fmt_ratio(cpu_wall)} "
              f"| {fmt_load(j)} "
              f"| {note} |")
    w("")

    # Memory ---------------------------------------------------------------
    w("## Memory (MiB)")
    w("")
    w("| scene | tets | size | mapper | RSS after load | peak RSS | peak − load "
      "| (peak − load) / ray-cast's |")
    w("|---|---:|---:|---|---:|---:|---:|---:|")
    for c in configs(jobs):
        s, z = c["scene"], c["size"]
        rc = idx.get((s, z, "raycast"))
        for m in mappers:
            j = idx.get((s, z, m))
            w(f"| {c['label']} | {fmt_count(tets_of(jobs, s))} | {z} | {MAPPER_LABELS[m]} "
              f"| {fmt_mib(mib(res(j, 'rss_load_kib')))} | {fmt_mib(mib(res(j, 'peak_total_kib')))} "
              f"| {fmt_mib(mib(mapper_delta_kib(j)))} "
              f"| {fmt_ratio(ratio(mapper_delta_kib(j), mapper_delta_kib(rc)))} |")
    w("")

    # Image error ----------------------------------------------------------
    w("## Image error (first view; RGB levels 0..255: mean abs / max abs / "
      f"% of pixels with a channel off by > {ERROR_LEVELS})")
    w("")
    w("| scene | size | coverage | mapper | vs reference | vs reference, ±1 px: % > 8 "
      "| vs ray-cast | vs ray-cast, ±1 px: % > 8 |")
    w("|---|---:|---:|---|---|---:|---|---:|")
    for c in configs(jobs):
        s, z = c["scene"], c["size"]
        ref = idx.get((s, z, "reference"))
        cov = ref.get("coverage") if ref else None
        for m in mappers:
            j = idx.get((s, z, m)) or {}
            er, ec = j.get("err_ref"), j.get("err_raycast")
            cov_s = "—" if cov is None else f"{100 * cov:.0f}%"
            w(f"| {c['label']} | {z} | {cov_s} "
              f"| {MAPPER_LABELS[m]} | {err_cell(er)} "
              f"| {shift_pct(er)} | {err_cell(ec)} | {shift_pct(ec)} |")
    w("")

    # Plots and images ---------------------------------------------------------
    if meta.get("plots"):
        w("## Plots")
        w("")
        for p in meta["plots"]:
            w(f"![{p}]({link_prefix}{p})")
            w("")
    if meta.get("montages"):
        w("## Images")
        w("")
        w("Top row: each mapper's first view; bottom row: |mapper − reference| "
          "(max over RGB), amplified ×4. Full-size images: in the run's work folder (`--work-dir`, " + f"`{Path(meta['run_dir']).name}/images`).")
        w("")
        for p in meta["montages"]:
            w(f"- [{p}]({link_prefix}{p})")
        w("")

    # Problems ---------------------------------------------------------------
    issues = [j for j in jobs if j["status"] != "ok" or j.get("reason") or j.get("warnings")]
    if issues:
        w("## Skipped, failed, capped and warnings")
        w("")
        for j in issues:
            line = f"- {j['scene']} {j['size']} {j['mapper']}: {status_note(j) or 'ok'}"
            if j.get("warnings"):
                line += f" — log `{j['log']}`: " + " | ".join(
                    x[:160] for x in j["warnings"][:2])
            w(line)
        w("")
    w("## Scenes")
    w("")
    for name, st in meta["scene_settings"].items():
        w(f"- **{name}**: mesh `{shown_path(st['mesh'])}`, array `{st['array']}`, colour map "
          f"'{st['colormap']}', opacity `{st['opacity']}` (% of the scalar range), unit distance "
          f"= diagonal / 100, camera azimuth {st['azimuth']:g}°, elevation {st['elevation']:g}°,"
          f" zoom {st['zoom']:g}")
    w("")
    return "\n".join(out)


def make_plots(data, results_dir, stem):
    """time vs tets (one panel per size) and time vs pixels (one panel per scene)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter
    jobs, meta = data["jobs"], data["meta"]
    mappers = [m for m in ALL_MAPPERS if m in meta["mappers"]]
    sizes = sorted({j["size"] for j in jobs})
    scenes = list(dict.fromkeys(j["scene"] for j in jobs))
    labels = {j["scene"]: j["label"] for j in jobs}
    families = list(dict.fromkeys(j["family"] for j in jobs))
    idx = index_jobs(jobs)
    family_marker = {"wavelet": "o", "brain": "s", "delaunay": "^"}
    files = []

    def draw(ax, points_for):
        """points_for(m) -> [(x, job)]; one solid line per mapper and scene family
        through the rotated medians, hollow markers for the first frames."""
        for m in mappers:
            color, _ = PLOT_STYLE[m]
            for fam in families:
                # By x alone: variants of one scene share x, and a job stopped
                # by the cap has no rotated median to compare.
                pts = sorted(((x, res(j, "rotated_median_s"), res(j, "first_s"))
                              for x, j in points_for(m)
                              if j["family"] == fam and res(j, "first_s")), key=lambda p: p[0])
                if not pts:
                    continue
                marker = family_marker.get(fam, "o")
                rot = [(x, y) for x, y, _ in pts if y]
                if rot:
                    ax.plot([p[0] for p in rot], [p[1] for p in rot], "-", marker=marker,
                            color=color, lw=1.8, ms=5)
                ax.plot([p[0] for p in pts], [p[2] for p in pts], linestyle="none",
                        marker=marker, mfc="none", color=color, ms=6, alpha=0.7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.grid(True, which="major", alpha=0.35)
        ax.grid(True, which="minor", alpha=0.12)

    handles = [Line2D([], [], color=PLOT_STYLE[m][0], lw=1.8, label=MAPPER_LABELS[m])
               for m in mappers]
    handles += [Line2D([], [], color="grey", linestyle="none", marker=family_marker.get(f, "o"),
                       label=f) for f in families]
    handles.append(Line2D([], [], color="grey", linestyle="none", marker="o", mfc="none",
                          label="first frame (hollow)"))

    # time vs tets
    fig, axes = plt.subplots(1, len(sizes), figsize=(5.5 * len(sizes), 4.8), squeeze=False)
    for ax, size in zip(axes[0], sizes):
        def pts(m, size=size):
            return [(tets_of(jobs, s), idx[(s, size, m)]) for s in scenes
                    if (s, size, m) in idx]
        draw(ax, pts)
        ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: fmt_count(int(round(x)))))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("tetrahedra")
        ax.set_title(f"{size}x{size}", fontsize=10)
    axes[0][0].set_ylabel("seconds per frame")
    axes[0][0].legend(handles=handles, fontsize=7, loc="upper left")
    fig.suptitle("Render time vs tetrahedra (log-log): lines join the rotated-frame medians "
                 "of one mapper on one scene family", fontsize=9)
    fig.tight_layout()
    name = f"{stem}-time-vs-tets.png"
    fig.savefig(results_dir / name, dpi=100)
    plt.close(fig)
    files.append(name)

    # time vs pixels
    if len(sizes) > 1:
        ncols = min(3, len(scenes))
        nrows = math.ceil(len(scenes) / ncols)
        fig, axes = plt.subplots(nrows, ncols, figsize=(5 * ncols, 4.2 * nrows), squeeze=False)
        for k, s in enumerate(scenes):
            ax = axes[k // ncols][k % ncols]

            def pts(m, s=s):
                return [(z * z, idx[(s, z, m)]) for z in sizes if (s, z, m) in idx]
            draw(ax, pts)
            ax.xaxis.set_major_locator(FixedLocator([z * z for z in sizes]))
            ax.xaxis.set_major_formatter(FuncFormatter(
                lambda x, _: f"{int(round(math.sqrt(x)))}²"))
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.xaxis.set_minor_locator(FixedLocator([]))
            ax.set_xlabel("pixels")
            ax.set_title(f"{labels[s]} ({fmt_count(tets_of(jobs, s))} tets)", fontsize=9)
        for k in range(len(scenes), nrows * ncols):
            axes[k // ncols][k % ncols].axis("off")
        for row in axes:
            row[0].set_ylabel("seconds per frame")
        axes[0][0].legend(handles=handles[:len(mappers)] + handles[-1:], fontsize=7,
                          loc="upper left")
        fig.suptitle("Render time vs image pixels (log-log): solid = median rotated frame, "
                     "hollow = first frame", fontsize=9)
        fig.tight_layout()
        name = f"{stem}-time-vs-pixels.png"
        fig.savefig(results_dir / name, dpi=100)
        plt.close(fig)
        files.append(name)
    return files


def make_montages(data, results_dir, stem):
    """Per scene, at the smallest size: the mappers' images and |diff| to the reference."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    jobs = data["jobs"]
    idx = index_jobs(jobs)
    size = min(j["size"] for j in jobs)
    order = ["reference"] + [m for m in ALL_MAPPERS if m in data["meta"]["mappers"]]
    files = []
    for scene in dict.fromkeys(j["scene"] for j in jobs):
        panels = []
        for m in order:
            j = idx.get((scene, size, m))
            path = res(j, "image")
            if path and Path(path).is_file():
                panels.append((m, j, read_png(path)[::-1]))
        if not panels:
            continue
        ref = next((img for m, _, img in panels if m == "reference"), None)
        fig, axes = plt.subplots(2, len(panels), figsize=(2.6 * len(panels), 5.6),
                                 squeeze=False)
        for k, (m, j, img) in enumerate(panels):
            axes[0][k].imshow(img, interpolation="nearest")
            axes[0][k].set_title(MAPPER_LABELS[m].replace(" (", "\n("), fontsize=7)
            if ref is not None and m != "reference":
                d = np.abs(img.astype(np.int16) - ref.astype(np.int16)).max(axis=2)
                axes[1][k].imshow(np.clip(4 * d, 0, 255), cmap="gray", vmin=0, vmax=255,
                                  interpolation="nearest")
                e = j.get("err_ref")
                if e:
                    axes[1][k].set_xlabel(f"mean {e['mean']:.2f}, max {e['max']}, "
                                          f">8: {100 * e['frac']:.1f}%", fontsize=7)
            else:
                axes[1][k].axis("off")
                first = res(j, "first_s")
                axes[1][k].text(0.5, 0.5, f"reference\nfirst frame {fmt_time(first)} s",
                                ha="center", va="center", fontsize=8,
                                transform=axes[1][k].transAxes)
            for row in (0, 1):
                axes[row][k].set_xticks([])
                axes[row][k].set_yticks([])
        label = next(j["label"] for j in jobs if j["scene"] == scene)
        fig.suptitle(f"{label}, {size}x{size}: images (top) and |image − reference| ×4 "
                     f"(bottom)", fontsize=9)
        fig.tight_layout()
        name = f"{stem}-images-{scene}-{size}.png"
        fig.savefig(results_dir / name, dpi=110)
        plt.close(fig)
        files.append(name)
    return files


def write_reports(data, results_dir, stem, latest=True):
    results_dir.mkdir(parents=True, exist_ok=True)
    compare_images(data["jobs"])
    try:
        data["meta"]["plots"] = make_plots(data, results_dir, stem)
        data["meta"]["montages"] = make_montages(data, results_dir, stem)
    except ImportError as exc:
        print(f"warning: no plots ({exc}); apt-get install -y python3-matplotlib",
              file=sys.stderr)
        data["meta"]["plots"], data["meta"]["montages"] = [], []
    # The run directory's raw.json keeps this machine's paths (--report-only
    # redoes a report from it); the copy in results/ does not.
    (results_dir / f"{stem}.json").write_text(json.dumps(shown_paths(data), indent=1))
    md_path = results_dir / f"{stem}.md"
    md_path.write_text(markdown_report(data, link_prefix="") + "\n")
    print(f"wrote {md_path}")
    if latest:
        rel = os.path.relpath(results_dir, BENCH)
        text = markdown_report(data, link_prefix=f"{rel}/", readme="README.md")
        (BENCH / "RESULTS.md").write_text(
            f"<!-- latest run; copy of {rel}/{stem}.md with links relative to bench/ -->\n"
            + text + "\n")
        print(f"wrote {BENCH / 'RESULTS.md'}")
    return md_path


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------

def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                epilog=__doc__.split("\n\n", 1)[1],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", help="comma-separated scene names "
                                    f"(default: {PROFILES['default']['scenes']})")
    p.add_argument("--sizes", help="comma-separated square image sizes in pixels "
                                   f"(default {PROFILES['default']['sizes']})")
    p.add_argument("--mappers", default=",".join(DEFAULT_MAPPERS),
                   help=f"comma-separated subset of {','.join(ALL_MAPPERS)} "
                        f"(default {','.join(DEFAULT_MAPPERS)})")
    p.add_argument("--frames", type=int, help="rotated frames after the first (default 5)")
    p.add_argument("--rotate", type=float, default=5.0,
                   help="degrees of azimuth per rotated frame (default 5)")
    p.add_argument("--cap-seconds", type=float,
                   help="render-time cap per mapper x scene x size job (default 120)")
    p.add_argument("--threads", type=int, default=len(os.sched_getaffinity(0)),
                   help="threads of the OpenMP backend and the ray-cast mapper "
                        "(default: the CPUs this process may use)")
    p.add_argument("--quick", action="store_true",
                   help=f"smoke test, < 3 min: {PROFILES['quick']}")
    p.add_argument("--large", action="store_true",
                   help="add wavelet48, wavelet64 (10.5M tets), brain1mm (10.9M) and "
                        "delaunay200k to the default scenes")
    p.add_argument("--retry-busy", type=float, default=0.3, metavar="CORES",
                   help="after all jobs, re-run those during which other processes kept "
                        "more than CORES cores busy, and keep the less contended attempt "
                        "(default 0.3)")
    p.add_argument("--retry-passes", type=int,
                   help="how many times to retry busy jobs (default 1, with --quick 0; 0: never)")
    p.add_argument("--repeat", type=int, default=1, metavar="N",
                   help="run every job N times in N rounds over all jobs and keep each job's "
                        "fastest attempt (default 1); for shared hosts whose load varies")
    p.add_argument("--repeat-mappers", type=lambda v: [m for m in v.split(",") if m],
                   help="with --repeat: only these mappers' jobs are repeated (default all)")
    p.add_argument("--no-reference", action="store_true",
                   help="skip the reference renders (no image errors against it)")
    p.add_argument("--build", type=Path, default=DEFAULT_BUILD,
                   help="build tree whose lib/python3/dist-packages holds the module "
                        f"(default {DEFAULT_BUILD})")
    p.add_argument("--no-snapshot", action="store_true",
                   help="import the module straight from --build instead of a copy made "
                        "at the start (a rebuild during the run would then mix binaries)")
    p.add_argument("--work-dir", type=Path, default=DEFAULT_WORK,
                   help=f"cached meshes, per-run images, logs, raw JSON (default {DEFAULT_WORK})")
    p.add_argument("--results-dir", type=Path, default=DEFAULT_RESULTS,
                   help="where the report, JSON and plots go (default bench/results)")
    p.add_argument("--stem", help="file name stem of the report (default <date>-<host>)")
    p.add_argument("--no-latest", action="store_true", help="do not overwrite bench/RESULTS.md")
    p.add_argument("--note", help="a note printed at the top of the report")
    p.add_argument("--dry-run", action="store_true", help="print the job plan and exit")
    p.add_argument("--list-scenes", action="store_true", help="print the scene names and exit")
    p.add_argument("--report-only", type=Path, metavar="RAW_JSON",
                   help="rebuild the report, plots and RESULTS.md from a run's JSON")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    profile = PROFILES["quick" if args.quick else "large" if args.large else "default"]
    args.scenes = args.scenes or profile["scenes"]
    args.sizes = args.sizes or profile["sizes"]
    args.frames = profile["frames"] if args.frames is None else args.frames
    args.cap_seconds = profile["cap"] if args.cap_seconds is None else args.cap_seconds
    if args.retry_passes is None:
        args.retry_passes = 0 if args.quick else 1
    args.mapper_list = [m.strip() for m in args.mappers.split(",") if m.strip()]
    bad = [m for m in args.mapper_list if m not in ALL_MAPPERS]
    if bad:
        p.error(f"unknown mapper(s) {bad}; choose from {','.join(ALL_MAPPERS)}")
    try:
        args.size_list = sorted({int(s) for s in args.sizes.split(",")})
    except ValueError:
        p.error(f"bad --sizes '{args.sizes}'")
    return args


def ensure_display(argv):
    """Re-run under xvfb-run when there is no X display."""
    if os.environ.get("DISPLAY"):
        return
    xvfb = shutil.which("xvfb-run")
    if not xvfb:
        sys.exit("error: no DISPLAY and no xvfb-run (apt-get install -y xvfb)")
    os.environ["CELLPROJ_BENCH_XVFB"] = "1"
    os.execv(xvfb, [xvfb, "-a", "-s", "-screen 0 1280x1024x24", sys.executable,
                    str(Path(__file__).resolve()), *argv])


def command_line(argv):
    script = os.path.relpath(Path(__file__).resolve(), Path.cwd())
    prefix = "xvfb-run -a " if os.environ.get("CELLPROJ_BENCH_XVFB") else ""
    return prefix + " ".join(shlex.quote(x) for x in [sys.executable, script, *argv])


def unique_stem(results_dir, stem):
    if not (results_dir / f"{stem}.md").exists():
        return stem
    k = 2
    while (results_dir / f"{stem}-{k}.md").exists():
        k += 1
    return f"{stem}-{k}"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    if args.worker:
        return worker(args.worker)
    if args.list_scenes:
        print("Scenes (" + __doc__.split("Scenes (")[1].split("\n\n")[0])
        return 0
    if args.report_only:
        data = json.loads(args.report_only.read_text())
        stem = args.stem or args.report_only.stem
        write_reports(data, args.results_dir, stem, latest=not args.no_latest)
        return 0

    scenes = [Scene(s.strip()) for s in args.scenes.split(",") if s.strip()]
    module = args.build / "lib" / "python3" / "dist-packages"
    if set(args.mapper_list) & set(CELLPROJ_MAPPERS) or not args.no_reference:
        if not (module / "cellprojection").is_dir():
            sys.exit(f"error: no cellprojection module in {module} (see --build)")
    if not args.dry_run:
        ensure_display(argv)

    for scene in scenes:
        scene.mesh = scene.prepare(args.work_dir) if not args.dry_run \
            else scene.mesh_path(args.work_dir)
        scene.points, scene.tets = vtu_counts(scene.mesh) if scene.mesh.is_file() \
            else (None, None)
    configs_ = sorted(((sc, z) for sc in scenes for z in args.size_list),
                      key=lambda c: ((c[0].tets or 0) * c[1] ** 2, c[1]))
    mappers = [m for m in RUN_ORDER if m in args.mapper_list
               or (m == "reference" and not args.no_reference)]
    if args.dry_run:
        for sc, z in configs_:
            print(f"{sc.name:14s} {fmt_count(sc.tets):>7s} tets {z:5d}px: {' '.join(mappers)}")
        return 0

    now = datetime.datetime.now()
    host = socket.gethostname().split(".")[0]
    stem = unique_stem(args.results_dir, args.stem or f"{now:%Y-%m-%d}-{host}")
    run_dir = args.work_dir / f"run-{now:%Y%m%d-%H%M%S}"
    for sub in ("jobs", "images", "logs"):
        (run_dir / sub).mkdir(parents=True, exist_ok=True)
    files, snapshot_warning = module_files(args.build), None
    if not args.no_snapshot:
        module, files, snapshot_warning = snapshot_module(args.build, run_dir / "module")
        if snapshot_warning:
            print(f"warning: {snapshot_warning}", flush=True)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(module)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))

    runner = Runner(args, run_dir, env)
    runner.meta = {
        "date": f"{now:%Y-%m-%d %H:%M}", "started": now.isoformat(timespec="seconds"),
        "command": command_line(argv), "note": args.note,
        "machine": machine_info(args.threads), "build": {**build_info(args.build, files), "module_dir": str(module),
                  "snapshot": not args.no_snapshot, "warning": snapshot_warning},
        "frames": args.frames, "rotate": args.rotate, "cap": args.cap_seconds,
        "threads": args.threads, "mappers": mappers, "sizes": args.size_list,
        "run_dir": str(run_dir), "load_start": loadavg(),
        "scene_settings": {sc.name: {"mesh": str(sc.mesh), **sc.settings} for sc in scenes},
    }
    print(f"run directory {run_dir}; {len(configs_)} scene x size configurations, "
          f"mappers {', '.join(mappers)}", flush=True)
    t0 = time.perf_counter()
    for sc, z in configs_:
        for m in mappers:
            runner.run({"scene": sc.name, "label": sc.label, "family": sc.family,
                        "variants": sc.variants, "size": z, "mapper": m, "mesh": str(sc.mesh),
                        "settings": sc.settings, "tets_est": sc.tets or 1,
                        "frames": 0 if m == "reference" else args.frames})
    runner.meta["retry_busy"] = args.retry_busy if args.retry_passes > 0 else None
    if args.retry_passes > 0:
        runner.retry_busy(args.retry_busy, args.retry_passes)
    runner.meta["repeat"] = args.repeat
    runner.meta["repeat_mappers"] = args.repeat_mappers
    if args.repeat > 1:
        runner.repeat_all(args.repeat - 1, args.repeat_mappers)
    runner.meta["duration_s"] = time.perf_counter() - t0
    runner.meta["load_end"] = loadavg()
    runner.meta["git_commit_end"] = machine_info(args.threads)["git_commit"]
    if args.no_snapshot:
        changed = build_info(args.build, module_files(args.build)).get("module_sha256")
        if changed != runner.meta["build"].get("module_sha256"):
            runner.meta["build"]["warning"] = "the module in the build tree changed during the run"
    runner.save()
    write_reports({"meta": runner.meta, "jobs": runner.jobs}, args.results_dir, stem,
                  latest=not args.no_latest)
    print(f"raw data {run_dir / 'raw.json'}; total {runner.meta['duration_s'] / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
