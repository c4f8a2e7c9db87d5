# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark Barney (through ANARI / pynari) as a peer of our tetrahedral renderer.

Why: Barney is an open-source GPU ray marcher for unstructured meshes. Running it
on the very scene our VTK benchmark renders (same tetrahedra, point scalars,
camera, transfer function and image size) gives a time per frame and an image
error that can stand beside ours. Barney is a Monte-Carlo path tracer, so its
error has two parts: noise, which more samples per pixel remove, and the
difference of its lighting model (a scattering medium lit by an ambient light)
from our emission-absorption integral, which they do not. The script reports
both: each image against ours.png and against Barney's own converged image.

How: the benchmark exports a scene directory (scene.json, points.f32,
scalars.f32, tets.u32, ours.png); then

    python3 barney_peer.py DIR [--spp 1,4,16,64] [--converged 1024]
                               [--frames 5] [--limit-seconds 400]
                               [--tf-mode matched|literal] [--denoise]
                               [--out DIR/barney.md] [--json DIR/barney.json]

It needs numpy, pillow and pynari (pip install pynari); pynari picks Barney's
CUDA back end when it sees a GPU, else its much slower CPU (embree) back end.
It writes DIR/barney-spp<N>.png, DIR/barney-converged.png, a markdown table
(printed too) and the numbers as JSON.

Three things about Barney as shipped in pynari 1.4.0 shape what the script
hands it (each was found by rendering test scenes):
- tetrahedra of negative orientation (VTK's rule: (p1-p0)x(p2-p0).(p3-p0) > 0)
  do not render, so such cells get their last two points swapped;
- a valueRange (lo, hi) passed as FLOAT32_BOX1 maps lo to the top of the table;
- the extinction it applies is (a constant k) * opacity * unitDistance per unit
  length, not VTK's -ln(1 - opacity) / unitDistance.
The default --tf-mode matched measures the last two on a tiny probe scene at
start-up and sets the range, opacity table and unitDistance so that Barney's
medium has VTK's extinction; --tf-mode literal passes the scene's values as
they are, for comparison.
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time

import numpy as np

VTK_TETRA = 10
# Pixels whose worst channel differs by more than this many 8-bit levels count as "differing".
LEVEL_THRESHOLD = 8
# The converged image is accumulated over renders of at most this many samples,
# so that the time limit is checked between renders.
CONVERGED_CHUNK = 64
# Opacity 1 means infinite extinction in VTK's model; cap it so that it stays finite.
MAX_OPACITY = 1.0 - 1e-6
# The cells of a unit cube split around its main diagonal, every one positively oriented.
CUBE_CORNERS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], np.float32)
CUBE_TETS = np.array([[0, 4, 6, 7], [0, 6, 2, 7], [0, 2, 3, 7],
                      [0, 3, 1, 7], [0, 1, 5, 7], [0, 5, 4, 7]], np.uint32)


def log(*args):
    # Flush every line: the script runs under a time limit and may be killed.
    print(*args, flush=True)


def fail(message):
    print(f"barney_peer: error: {message}", file=sys.stderr, flush=True)
    sys.exit(2)


class Deadline:
    """Stops new renders once the time budget is spent, so partial results still get written."""

    def __init__(self, seconds):
        self.end = time.monotonic() + seconds
        self.hit = False

    def expired(self):
        if time.monotonic() >= self.end:
            self.hit = True
        return self.hit


# ----------------------------------------------------------------------------- scene


def read_binary(path, dtype, count, what):
    expected = count * np.dtype(dtype).itemsize
    try:
        actual = os.path.getsize(path)
    except OSError:
        fail(f"missing {what} file {path}")
    if actual != expected:
        fail(f"{path}: {actual} bytes, but scene.json's counts need {expected}")
    return np.fromfile(path, dtype=np.dtype(dtype).newbyteorder("<")).astype(dtype, copy=False)


def orient_tets(points, tets, chunk=1 << 20):
    """Swaps the last two points of negatively oriented cells in place; returns (flipped, degenerate)."""
    flipped = degenerate = 0
    for start in range(0, len(tets), chunk):
        t = tets[start:start + chunk]
        p0, p1, p2, p3 = (points[t[:, i]].astype(np.float64) for i in range(4))
        volume = np.einsum("ij,ij->i", np.cross(p1 - p0, p2 - p0), p3 - p0)
        negative = volume < 0
        t[negative, 2], t[negative, 3] = t[negative, 3], t[negative, 2].copy()
        flipped += int(negative.sum())
        degenerate += int((volume == 0).sum())
    return flipped, degenerate


def load_scene(directory):
    path = os.path.join(directory, "scene.json")
    try:
        with open(path) as f:
            scene = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"cannot read {path}: {e}")
    try:
        n_tets, n_points = int(scene["tetrahedra"]), int(scene["points"])
        width, height = (int(v) for v in scene["size"])
        tf = scene["transfer"]
        lo, hi = (float(v) for v in tf["range"])
        rgb = np.asarray(tf["rgb"], dtype=np.float32)
        opacity = np.asarray(tf["opacity"], dtype=np.float32)
        unit = float(tf.get("unit_distance", 1.0))
        cameras = scene["cameras"]
        background = [float(v) for v in scene.get("background", [0, 0, 0])]
        for view in cameras:
            for key in ("position", "focal_point", "view_up"):
                if len(view[key]) != 3:
                    raise ValueError(f"camera {key} must have 3 components")
            float(view["view_angle"])
    except (KeyError, TypeError, ValueError) as e:
        fail(f"{path}: malformed ({e!r})")
    if n_tets <= 0 or n_points <= 0 or width <= 0 or height <= 0:
        fail(f"{path}: counts and size must be positive")
    if rgb.ndim != 2 or rgb.shape[1] != 3 or len(rgb) < 2 or opacity.shape != (len(rgb),):
        fail(f"{path}: transfer rgb must be K x 3 and opacity K long (K >= 2); "
             f"got {rgb.shape} and {opacity.shape}")
    if not hi > lo or not unit > 0:
        fail(f"{path}: transfer range must be increasing and unit_distance positive")
    if not cameras:
        fail(f"{path}: no cameras")
    if len(background) != 3:
        fail(f"{path}: background must be RGB")

    points = read_binary(os.path.join(directory, "points.f32"), np.float32, 3 * n_points, "points")
    scalars = read_binary(os.path.join(directory, "scalars.f32"), np.float32, n_points, "scalars")
    tets = read_binary(os.path.join(directory, "tets.u32"), np.uint32, 4 * n_tets, "tets")
    if tets.max() >= n_points:
        fail(f"tets.u32 refers to point {int(tets.max())}, but there are only {n_points} points")
    points = points.reshape(n_points, 3)
    tets = np.ascontiguousarray(tets.reshape(n_tets, 4))
    flipped, degenerate = orient_tets(points, tets)
    return {
        "name": scene.get("name", os.path.basename(os.path.abspath(directory))),
        "n_tets": n_tets, "n_points": n_points, "width": width, "height": height,
        "background": background, "range": (lo, hi), "rgb": rgb, "opacity": opacity,
        "unit_distance": unit, "cameras": cameras, "points": points, "scalars": scalars,
        "tets": tets.reshape(-1), "flipped": flipped, "degenerate": degenerate,
    }


def load_png(path, width, height):
    """Returns an 8-bit RGB array (row 0 = top), or None if the file is absent or another size."""
    if not os.path.exists(path):
        return None
    from PIL import Image  # here, so that the scene reader needs numpy alone

    img = np.asarray(Image.open(path).convert("RGB"))
    if img.shape[:2] != (height, width):
        log(f"warning: {path} is {img.shape[1]}x{img.shape[0]}, not {width}x{height}; not compared")
        return None
    return img


# ----------------------------------------------------------------------------- ANARI


def import_pynari():
    try:
        import pynari
    except ImportError as e:
        fail(f"cannot import pynari ({e}); install it with 'pip install pynari'")
    return pynari


def pynari_version():
    try:
        from importlib.metadata import version
        return version("pynari")
    except Exception:
        return "unknown"


def make_field(anari, device, points, scalars, tets):
    field = device.newSpatialField("unstructured")
    field.setParameterArray1D("vertex.position", anari.FLOAT32_VEC3, np.ascontiguousarray(points))
    field.setParameterArray1D("vertex.data", anari.FLOAT32, np.ascontiguousarray(scalars))
    field.setParameterArray1D("index", anari.UINT32, np.ascontiguousarray(tets))
    n = len(tets) // 4
    field.setParameterArray1D("cell.index", anari.UINT32, np.arange(0, 4 * n, 4, dtype=np.uint32))
    field.setParameterArray1D("cell.type", anari.UINT8, np.full(n, VTK_TETRA, np.uint8))
    field.commitParameters()
    return field


def make_volume_world(anari, device, field, tf):
    """A transferFunction1D volume over the field; tf holds what Barney is handed (see barney_tf)."""
    volume = device.newVolume("transferFunction1D")
    volume.setParameter("value", anari.SPATIAL_FIELD, field)
    volume.setParameter("color", anari.ARRAY,
                        device.newArray1D(anari.FLOAT32_VEC3, np.ascontiguousarray(tf["rgb"], np.float32)))
    volume.setParameter("opacity", anari.ARRAY,
                        device.newArray1D(anari.FLOAT32, np.ascontiguousarray(tf["opacity"], np.float32)))
    volume.setParameter("valueRange", anari.FLOAT32_BOX1, tuple(float(v) for v in tf["value_range"]))
    volume.setParameter("unitDistance", anari.FLOAT32, float(tf["unit_distance"]))
    volume.commitParameters()
    world = device.newWorld()
    world.setParameterArray1D("volume", anari.VOLUME, [volume])
    world.commitParameters()
    return volume, world


def set_camera(anari, camera, view, aspect):
    """Commits a VTK camera (full vertical view angle in degrees) as an ANARI perspective camera."""
    position = np.asarray(view["position"], dtype=np.float64)
    direction = np.asarray(view["focal_point"], dtype=np.float64) - position
    direction /= np.linalg.norm(direction)
    up = np.asarray(view["view_up"], dtype=np.float64)
    # VTK tolerates a view_up that is not orthogonal to the view direction; make it so
    # rather than rely on the back end doing the same.
    up = up - np.dot(up, direction) * direction
    up /= np.linalg.norm(up)
    camera.setParameter("position", anari.FLOAT32_VEC3, tuple(float(v) for v in position))
    camera.setParameter("direction", anari.FLOAT32_VEC3, tuple(float(v) for v in direction))
    camera.setParameter("up", anari.FLOAT32_VEC3, tuple(float(v) for v in up))
    camera.setParameter("fovy", anari.FLOAT32, math.radians(float(view["view_angle"])))
    camera.setParameter("aspect", anari.FLOAT32, aspect)
    camera.commitParameters()


def restart_accumulation(anari, camera, view, aspect):
    """Commits the view so that the next render starts a fresh accumulation.

    Barney keeps accumulating across renders unless a committed value changed, and
    re-committing identical values does not count; so commit a slightly moved camera
    first. (Changing pixelSamples also restarts it.)
    """
    nudged = dict(view, position=[float(v) + 1e-3 for v in view["position"]])
    set_camera(anari, camera, nudged, aspect)
    set_camera(anari, camera, view, aspect)


def set_pixel_samples(anari, renderer, spp):
    renderer.setParameter("pixelSamples", anari.INT32, int(spp))
    renderer.commitParameters()


def set_ambient(anari, renderer, radiance):
    renderer.setParameter("ambientRadiance", anari.FLOAT32, float(radiance))
    renderer.commitParameters()


def make_renderer(anari, device, background, spp=1):
    renderer = device.newRenderer("default")
    renderer.setParameter("background", anari.FLOAT32_VEC4, (*background, 1.0))
    renderer.setParameter("ambientRadiance", anari.FLOAT32, 1.0)
    set_pixel_samples(anari, renderer, spp)
    return renderer


def make_frame(anari, device, size, renderer, camera, world):
    frame = device.newFrame()
    frame.setParameter("size", anari.uint2, tuple(size))
    # Linear float rather than UFIXED8_VEC4: Barney's 8-bit conversion is min(255, floor(256 v)),
    # up to a level off VTK's round(255 v), which would bias every error figure.
    frame.setParameter("channel.color", anari.DATA_TYPE, anari.FLOAT32_VEC4)
    frame.setParameter("renderer", anari.OBJECT, renderer)
    frame.setParameter("camera", anari.OBJECT, camera)
    frame.setParameter("world", anari.OBJECT, world)
    frame.commitParameters()
    return frame


def read_linear(frame, width, height):
    """The color channel as float RGB with row 0 at the top."""
    rgba = np.array(frame.get("channel.color"), dtype=np.float32).reshape(height, width, 4)
    # ANARI's row 0 is the bottom of the image; PNG's is the top.
    return rgba[::-1, :, :3]


def read_image(frame, width, height):
    """The color channel as 8-bit RGB, quantized as VTK does."""
    rgb = read_linear(frame, width, height)
    return np.round(255.0 * np.clip(rgb, 0.0, 1.0)).astype(np.uint8)


def device_synchronizer():
    """A function that waits for all work on the GPU, and its name.

    pynari's render() asks ANARI to wait for the frame, but on Barney's CUDA
    back end (1.3.2) an image read straight after it came back torn: rows of
    the previous view above rows of the new one. So the timings also wait for
    the whole device (CuPy, where it is installed: it shares the process's
    primary CUDA context with Barney)."""
    try:
        import cupy

        cupy.cuda.runtime.getDeviceCount()
        return cupy.cuda.runtime.deviceSynchronize, "cudaDeviceSynchronize (CuPy)"
    except Exception:
        return (lambda: None), "none (no CuPy or no GPU): render() alone"


SYNC, SYNC_NAME = device_synchronizer()


def timed_render(frame):
    start = time.perf_counter()
    frame.render()
    SYNC()
    return 1000.0 * (time.perf_counter() - start)


# ----------------------------------------------------------------------------- transfer function


def probe_optical_depths(anari, device, a0, unit, value_range):
    """Optical depth through a unit cube of constant scalar 0.25 and of 0.75 (table opacity 0 -> a0).

    Black color makes the medium purely absorbing, so a white background seen through the
    cube is its transmittance, whatever the lighting.
    """
    points = np.concatenate([CUBE_CORNERS, CUBE_CORNERS + np.float32([2, 0, 0])])
    scalars = np.repeat(np.float32([0.25, 0.75]), len(CUBE_CORNERS))
    tets = np.concatenate([CUBE_TETS, CUBE_TETS + len(CUBE_CORNERS)]).reshape(-1)
    field = make_field(anari, device, points, scalars, tets)
    tf = {"rgb": np.zeros((2, 3), np.float32), "opacity": np.float32([0.0, a0]),
          "value_range": value_range, "unit_distance": unit}
    volume, world = make_volume_world(anari, device, field, tf)
    camera = device.newCamera("perspective")
    renderer = make_renderer(anari, device, [1.0, 1.0, 1.0], spp=256)
    size = 16
    frame = make_frame(anari, device, (size, size), renderer, camera, world)
    depths = []
    for x in (0.5, 2.5):
        # A narrow view down the cube's axis: every ray crosses it front to back (length < 1.002).
        view = {"position": [x, 0.5, 4.5], "focal_point": [x, 0.5, 0.5], "view_up": [0, 1, 0],
                "view_angle": 6.0}
        restart_accumulation(anari, camera, view, 1.0)
        frame.render()
        transmittance = float(read_linear(frame, size, size)[..., 0].mean())
        depths.append(-math.log(max(transmittance, 1e-6)))
    del frame, renderer, camera, world, volume, field
    return depths


def probe_barney_tf(anari, device):
    """Measures how Barney maps valueRange and opacity to extinction (see the module docstring)."""
    a0, unit = 0.02, 1.0
    for _ in range(5):
        d25, d75 = probe_optical_depths(anari, device, a0, unit, (0.0, 1.0))
        total = d25 + d75  # = k * a0 * unit * (0.25 + 0.75) in the linear model, either way round
        if 0.4 <= total <= 4.0 or (total < 0.4 and a0 >= 1.0):
            break
        a0 = min(1.0, a0 * 1.5 / max(total, 1e-3))
    if total < 1e-3:
        # The probe cube stayed transparent even at full opacity: nothing to calibrate with.
        return {"failed": True, "depths": [d25, d75], "linear": False, "range_swapped": False, "k": 0.0}
    swapped = d25 > d75
    k = total / (a0 * unit)
    # Linearity: with the full table (opacity up to 1) and unitDistance 1/k, the linear model
    # predicts depths 0.25 and 0.75; VTK's -ln(1 - a) model would give a larger ratio than 3.
    lin = probe_optical_depths(anari, device, 1.0, 1.0 / k, (0.0, 1.0))
    ratio = max(lin) / max(min(lin), 1e-6)
    return {"range_swapped": swapped, "k": k, "probe_opacity": a0, "depths": [d25, d75],
            "linearity_depths": lin, "linear": abs(ratio - 3.0) < 0.5}


def barney_tf(scene, mode, probe):
    """The table, range and unitDistance handed to Barney, so that its medium matches VTK's."""
    lo, hi = scene["range"]
    tf = {"rgb": scene["rgb"], "opacity": scene["opacity"], "value_range": (lo, hi),
          "unit_distance": scene["unit_distance"], "mode": mode}
    if mode == "literal" or probe is None or probe.get("failed"):
        return tf
    if probe["range_swapped"]:
        tf["value_range"] = (hi, lo)
    if not probe["linear"]:
        # Not the medium measured with pynari 1.4.0; hand over VTK's values with the range fixed.
        return tf
    # VTK: extinction = -ln(1 - a) / unit_distance per unit length.
    # Barney: extinction = k * table * unitDistance. Keep the table within [0, 1].
    extinction = -np.log1p(-np.minimum(scene["opacity"].astype(np.float64), MAX_OPACITY)) / scene["unit_distance"]
    peak = float(extinction.max())
    if peak > 0:
        tf["opacity"] = (extinction / peak).astype(np.float32)
        tf["unit_distance"] = peak / probe["k"]
    return tf


# ----------------------------------------------------------------------------- metrics


def image_errors(image, reference):
    diff = image.astype(np.float64) - reference.astype(np.float64)
    return {
        "rmse": float(np.sqrt(np.mean(diff * diff))),
        "mean_abs": float(np.mean(np.abs(diff))),
        "frac_over": float(np.mean(np.abs(diff).max(axis=2) > LEVEL_THRESHOLD)),
    }


def rmse(image, reference):
    return image_errors(image, reference)["rmse"]


def gpu_name():
    try:
        out = subprocess.run(["nvidia-smi", "--query-gpu=name", "--format=csv,noheader"],
                             capture_output=True, text=True, timeout=20)
        names = [line.strip() for line in out.stdout.splitlines() if line.strip()]
        return ", ".join(names) if out.returncode == 0 and names else None
    except Exception:
        return None


# ----------------------------------------------------------------------------- runs


class Session:
    """The ANARI objects of the benchmarked scene."""

    def __init__(self, anari, device, scene, tf):
        self.anari, self.scene = anari, scene
        self.aspect = scene["width"] / scene["height"]
        self.field = make_field(anari, device, scene["points"], scene["scalars"], scene["tets"])
        self.volume, self.world = make_volume_world(anari, device, self.field, tf)
        self.camera = device.newCamera("perspective")
        set_camera(anari, self.camera, scene["cameras"][0], self.aspect)
        self.renderer = make_renderer(anari, device, scene["background"])
        self.frame = make_frame(anari, device, (scene["width"], scene["height"]),
                                self.renderer, self.camera, self.world)

    def fresh(self, view, spp=None):
        if spp is not None:
            set_pixel_samples(self.anari, self.renderer, spp)
        restart_accumulation(self.anari, self.camera, view, self.aspect)

    def image(self):
        return read_image(self.frame, self.scene["width"], self.scene["height"])

    def settled_image(self):
        """The frame's image once two reads agree (see device_synchronizer),
        and how many reads differed from the next."""
        SYNC()
        image, changed = self.image(), 0
        for _ in range(SETTLE_READS):
            time.sleep(0.02)
            SYNC()
            again = self.image()
            if np.array_equal(again, image):
                break
            image, changed = again, changed + 1
        return image, changed


# Samples per pixel of the render that --ambient auto calibrates on, and the
# bounds of the radiance it may pick.
CALIBRATION_SPP = 16
AMBIENT_BOUNDS = (1.0, 1000.0)
# Reads of a compared image, at most, until two agree.
SETTLE_READS = 4


def calibrate_ambient(s, ours):
    """The ambient radiance that makes Barney's mean brightness over the volume
    equal ours. Its scattered light is linear in the radiance, and lit by 1 it
    is many times darker than our emission-absorption image, so an error
    against ours at radiance 1 would measure brightness alone; matched, it
    measures the lighting model's shape and the noise."""
    s.fresh(s.scene["cameras"][0], CALIBRATION_SPP)
    s.frame.render()
    ratio = mean_ratio(s.settled_image()[0], ours, s.scene["background"])
    if not ratio or not math.isfinite(ratio) or ratio <= 0:
        return 1.0, ratio
    return min(max(1.0 / ratio, AMBIENT_BOUNDS[0]), AMBIENT_BOUNDS[1]), ratio


def time_spp(s, views, spp, deadline):
    """Times of fresh spp-sample renders over the rotated views."""
    # One untimed render so that buffer reallocation after the pixelSamples change is not timed.
    s.fresh(views[0], spp)
    s.frame.render()
    times, reads = [], []
    for view in views:
        if deadline.expired():
            break
        s.fresh(view)
        times.append(timed_render(s.frame))
        # What reading the image adds: the frame with its image in host memory,
        # as our benchmark's wall time has it.
        start = time.perf_counter()
        s.image()
        reads.append(times[-1] + 1000.0 * (time.perf_counter() - start))
    return times, reads


def render_converged(s, view, total, deadline):
    """Accumulates renders of the compared view up to `total` samples per pixel or the deadline."""
    chunk = min(total, CONVERGED_CHUNK)
    s.fresh(view, chunk)
    done = 0
    while done < total and not (done > 0 and deadline.expired()):
        # Nothing is committed between these renders, so Barney keeps accumulating.
        s.frame.render()
        done += chunk
    return s.settled_image()[0], done


def save_png(path, image):
    from PIL import Image

    Image.fromarray(image, "RGB").save(path)
    log(f"wrote {path}")


def run_benchmark(s, args, ours, results, deadline):
    scene, reference_view = s.scene, s.scene["cameras"][0]
    views = scene["cameras"][1:1 + args.frames] or scene["cameras"][:1]
    results["timed_frames"] = len(views)
    images = {}
    for spp in args.spp:
        if deadline.expired():
            break
        times, reads = time_spp(s, views, spp, deadline)
        if not times:
            break
        row = {"spp": spp}
        results["rows"].append(row)
        row["times_ms"] = times
        row["median_ms"] = statistics.median(times) if times else None
        row["with_read_ms"] = statistics.median(reads)
        if deadline.expired():
            break
        s.fresh(reference_view)
        s.frame.render()
        images[spp], row["reads_changed"] = s.settled_image()
        save_png(os.path.join(args.dir, f"barney-spp{spp}.png"), images[spp])
        if ours is not None:
            row["vs_ours"] = image_errors(images[spp], ours)
        log(f"spp {spp}: median {fmt(row['median_ms'], '.2f')} ms over {len(times)} frame(s), "
            f"RMSE vs ours {fmt((row.get('vs_ours') or {}).get('rmse'), '.2f')}")

    if deadline.expired():
        return
    converged, done = render_converged(s, reference_view, args.converged, deadline)
    save_png(os.path.join(args.dir, "barney-converged.png"), converged)
    results["converged"] = {"spp": done, "requested_spp": args.converged}
    if done < args.converged:
        results["notes"].append(f"converged image stopped at {done} of {args.converged} spp (time limit)")
    if ours is not None:
        results["converged"]["vs_ours"] = image_errors(converged, ours)
        results["converged"]["mean_ratio_vs_ours"] = mean_ratio(converged, ours, scene["background"])
    for row in results["rows"]:
        if row["spp"] in images:
            row["rmse_vs_converged"] = rmse(images[row["spp"]], converged)
    peers = {}
    for name in sorted(os.listdir(args.dir)):
        if name.endswith(".png") and name != "ours.png" and not name.startswith("barney-"):
            other = load_png(os.path.join(args.dir, name), scene["width"], scene["height"])
            if other is not None:
                peers[name] = rmse(converged, other)
    results["converged_vs_peers"] = peers


def mean_ratio(image, reference, background):
    """Mean intensity of image over reference, over pixels where the reference is not background."""
    bg = np.round(255.0 * np.clip(np.asarray(background), 0, 1))
    mask = np.abs(reference.astype(np.float64) - bg).max(axis=2) > LEVEL_THRESHOLD
    if not mask.any():
        return None
    return float(image[mask].astype(np.float64).sum() / max(reference[mask].astype(np.float64).sum(), 1.0))


# ----------------------------------------------------------------------------- report


def fmt(value, spec):
    return "n/a" if value is None else format(value, spec)


def percent(fraction):
    return "n/a" if fraction is None else f"{100 * fraction:.2f} %"


def markdown(r):
    lines = [
        f"# Barney (pynari {r['pynari_version']}) on {r['scene']}",
        "",
        f"{r['tetrahedra']} tetrahedra, {r['points']} points, {r['width']}x{r['height']} image; "
        f"times over {r.get('timed_frames', 0)} rotated camera(s), errors at camera 0 in 8-bit levels.",
        "",
        "| spp | median ms | with the image read, ms | RMSE vs ours | mean abs | pixels > 8 levels | RMSE vs own converged |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in r["rows"]:
        e = row.get("vs_ours") or {}
        lines.append(
            f"| {row['spp']} | {fmt(row.get('median_ms'), '.2f')} | {fmt(row.get('with_read_ms'), '.2f')} | "
            f"{fmt(e.get('rmse'), '.2f')} | {fmt(e.get('mean_abs'), '.2f')} | {percent(e.get('frac_over'))} | "
            f"{fmt(row.get('rmse_vs_converged'), '.2f')} |")
    c = r.get("converged")
    if c:
        e = c.get("vs_ours") or {}
        lines.append(f"| converged {c['spp']} | | | {fmt(e.get('rmse'), '.2f')} | {fmt(e.get('mean_abs'), '.2f')} | "
                     f"{percent(e.get('frac_over'))} | 0 |")
    tf, probe = r["tf"], r.get("probe")
    lines += [
        "",
        f"- first frame (1 spp, includes Barney's BVH / macrocell build): {fmt(r.get('first_frame_ms'), '.1f')} ms",
        f"- set-up, field creation to first frame done: {fmt(r.get('setup_ms'), '.1f')} ms "
        f"(of which ANARI objects and commits {fmt(r.get('objects_ms'), '.1f')} ms); device start and "
        f"probe before it: {fmt(r.get('probe_ms'), '.1f')} ms",
        f"- GPU: {r['gpu'] or 'not detected'}; Barney back end: {r['backend']}",
        f"- pynari {r['pynari_version']}; renderer 'default', ambientRadiance "
        f"{r['ambient_radiance']:.4g}{ambient_how(r)}, no lights, "
        f"background {r['background']} (alpha 1); denoising {r['denoising']}; color read as FLOAT32_VEC4, "
        f"quantized round(255 clamp(v))",
        f"- transfer function mode {tf['mode']}: valueRange passed {fmt_pair(tf['value_range'])}, "
        f"unitDistance {tf['unit_distance']:.6g}, opacity table "
        f"{tf['table']}",
    ]
    if probe and probe.get("failed"):
        lines.append("- probe: the probe cube rendered transparent; nothing was calibrated")
    elif probe:
        lines.append(
            f"- probe: valueRange {'applied reversed' if probe['range_swapped'] else 'applied as given'}, "
            f"extinction = {probe['k']:.4g} x opacity x unitDistance per unit length "
            f"({'linear' if probe['linear'] else 'NOT linear'} in opacity)")
    lines += [
        f"- tetrahedra reoriented for Barney: {r['flipped']} of {r['tetrahedra']} ({r['degenerate']} degenerate)",
        f"- median ms: render() and then waiting for the device ({SYNC_NAME}); with the image read: "
        "and the float RGBA image copied to host memory, as our benchmark's wall time has its image",
        "- compared images were read until two reads agreed; reads that changed: "
        + (", ".join(f"{row['spp']} spp {row.get('reads_changed', 'n/a')}" for row in r["rows"]) or "n/a"),
        "- RMSE vs own converged is the noise part of the error; the converged image's RMSE vs ours is what "
        "more samples do not remove (Barney's scattering-medium lighting vs our emission-absorption integral)",
    ]
    ratio = (c or {}).get("mean_ratio_vs_ours")
    if ratio is not None:
        lines.append(f"- converged image intensity / ours over the non-background pixels of ours: {ratio:.3f}")
    for name, value in sorted(r.get("converged_vs_peers", {}).items()):
        lines.append(f"- converged image RMSE vs {name}: {value:.2f}")
    lines += [f"- note: {n}" for n in r["notes"]]
    return "\n".join(lines) + "\n"


def ambient_how(r):
    c = r.get("ambient_calibration")
    if not c:
        return ""
    return (f" (auto: at 1 a {c['spp']}-spp image had {fmt(c['ratio_at_1'], '.4f')} of our mean "
            "brightness; scattered light is linear in it)")


def fmt_pair(pair):
    return f"({pair[0]:.6g}, {pair[1]:.6g})"


def write_outputs(results, md_path, json_path):
    text = markdown(results)
    with open(md_path, "w") as f:
        f.write(text)
    with open(json_path, "w") as f:
        json.dump(results, f, indent=2)
    log("")
    log(text)
    log(f"wrote {md_path} and {json_path}")


# ----------------------------------------------------------------------------- main


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", help="scene directory written by the VTK benchmark")
    p.add_argument("--spp", default="1,4,16,64", help="comma-separated samples per pixel")
    p.add_argument("--converged", type=int, default=1024, help="samples per pixel of the converged image")
    p.add_argument("--frames", type=int, default=5, help="rotated cameras timed per spp (at most)")
    p.add_argument("--limit-seconds", type=float, default=400.0,
                   help="start no new render after this many seconds; write what there is")
    p.add_argument("--tf-mode", choices=("matched", "literal"), default="matched",
                   help="matched: probe Barney and hand it a range, table and unitDistance giving VTK's "
                        "extinction; literal: the scene's values as they are")
    p.add_argument("--ambient", default="auto",
                   help="ambientRadiance, or auto: the one that matches our mean brightness "
                        f"(from a {CALIBRATION_SPP}-spp render of camera 0)")
    p.add_argument("--denoise", action="store_true",
                   help="leave Barney's denoiser on (by default it is switched off so that the "
                        "images show raw Monte-Carlo noise)")
    p.add_argument("--out", help="markdown report (default DIR/barney.md)")
    p.add_argument("--json", help="numbers as JSON (default DIR/barney.json)")
    args = p.parse_args(argv)
    try:
        args.spp = [int(s) for s in args.spp.split(",") if s.strip()]
    except ValueError:
        p.error("--spp takes comma-separated integers")
    if not args.spp or min(args.spp) < 1 or args.converged < 1 or args.frames < 1:
        p.error("--spp values, --converged and --frames must be positive")
    if args.ambient != "auto":
        try:
            args.ambient = float(args.ambient)
        except ValueError:
            p.error("--ambient takes a number or auto")
    args.out = args.out or os.path.join(args.dir, "barney.md")
    args.json = args.json or os.path.join(args.dir, "barney.json")
    return args


def configure_denoising(want):
    """pynari cannot set the renderer's boolean 'denoise', so Barney's own config switch is used."""
    if want:
        return "on where the back end has a denoiser (--denoise)"
    if os.environ.get("BARNEY_CONFIG"):
        return f"as BARNEY_CONFIG={os.environ['BARNEY_CONFIG']!r} says (left as set)"
    # Must be set before the device is created.
    os.environ["BARNEY_CONFIG"] = "SKIP_DENOISING"
    return "off (BARNEY_CONFIG=SKIP_DENOISING)"


def main(argv=None):
    args = parse_args(argv)
    deadline = Deadline(args.limit_seconds)
    if not os.path.isdir(args.dir):
        fail(f"{args.dir} is not a directory")
    scene = load_scene(args.dir)
    ours = load_png(os.path.join(args.dir, "ours.png"), scene["width"], scene["height"])
    denoising = configure_denoising(args.denoise)
    anari = import_pynari()

    results = {
        "scene": scene["name"], "tetrahedra": scene["n_tets"], "points": scene["n_points"],
        "width": scene["width"], "height": scene["height"], "background": scene["background"],
        "pynari_version": pynari_version(), "gpu": gpu_name(),
        "backend": "CUDA" if anari.has_cuda_capable_gpu() else "CPU (embree)",
        "denoising": denoising, "ambient_radiance": 1.0, "lights": [],
        "flipped": scene["flipped"], "degenerate": scene["degenerate"], "rows": [], "notes": [],
    }
    if ours is None:
        results["notes"].append("ours.png missing or of another size: no errors against ours")
    if len(scene["cameras"]) < 2:
        results["notes"].append("no rotated cameras: camera 0 was timed")
    log(f"scene {scene['name']}: {scene['n_tets']} tets ({scene['flipped']} reoriented), "
        f"{scene['n_points']} points, {scene['width']}x{scene['height']}; "
        f"back end {results['backend']}, GPU {results['gpu']}")

    status = 0
    try:
        t0 = time.perf_counter()
        device = anari.newDevice("default")
        probe = probe_barney_tf(anari, device) if args.tf_mode == "matched" else None
        results["probe_ms"] = 1000.0 * (time.perf_counter() - t0)
        results["probe"] = probe
        tf = barney_tf(scene, args.tf_mode, probe)
        results["tf"] = {"mode": tf["mode"], "value_range": list(tf["value_range"]),
                         "unit_distance": float(tf["unit_distance"]),
                         "table": "as exported" if tf["opacity"] is scene["opacity"]
                         else "VTK extinction -ln(1-a)/unit_distance, scaled to peak 1"}
        if probe and probe.get("failed"):
            results["notes"].append("probe cube rendered transparent: transfer function passed as exported")
        elif probe and not probe["linear"]:
            results["notes"].append("probe: Barney's extinction is not linear in opacity; opacity "
                                    "table passed as exported")
        log(f"probe {fmt(probe, '')}; transfer function {results['tf']}")

        t0 = time.perf_counter()
        session = Session(anari, device, scene, tf)
        results["objects_ms"] = 1000.0 * (time.perf_counter() - t0)
        results["first_frame_ms"] = timed_render(session.frame)
        results["setup_ms"] = 1000.0 * (time.perf_counter() - t0)
        log(f"set-up {results['setup_ms']:.1f} ms (first frame {results['first_frame_ms']:.1f} ms)")
        if args.ambient == "auto" and ours is not None:
            radiance, ratio = calibrate_ambient(session, ours)
            results["ambient_radiance"] = radiance
            results["ambient_calibration"] = {"spp": CALIBRATION_SPP, "ratio_at_1": ratio}
        elif args.ambient != "auto":
            results["ambient_radiance"] = args.ambient
        set_ambient(anari, session.renderer, results["ambient_radiance"])
        log(f"ambientRadiance {results['ambient_radiance']:.4g}")
        run_benchmark(session, args, ours, results, deadline)
    except KeyboardInterrupt:
        results["notes"].append("interrupted")
        status = 1
    except Exception as e:  # keep what was measured; say what broke
        results["notes"].append(f"stopped by {type(e).__name__}: {e}")
        status = 1
    if deadline.hit:
        results["notes"].append(f"time limit of {args.limit_seconds:g} s reached: later renders skipped")
    results.setdefault("tf", {"mode": args.tf_mode, "value_range": list(scene["range"]),
                              "unit_distance": scene["unit_distance"], "table": "as exported"})
    write_outputs(results, args.out, args.json)
    return status


if __name__ == "__main__":
    sys.exit(main())
