# SPDX-License-Identifier: BSD-3-Clause
"""Scene setup shared by the CLI (``cellprojection.render``) and the benchmarks.

Everything needed to turn a mesh file into a rendered image:

* ``load_grid(path)``            - read any VTK dataset, return tetrahedra
* ``pick_scalars(grid, ...)``    - choose the scalar array to render
* ``load_colormap(spec)``        - ParaView preset name or JSON file
* ``parse_opacity(spec)``        - "s0:a0,s1:a1" list or JSON file
* ``make_property(...)``         - vtkVolumeProperty with matched nodes
* ``make_mapper(name, ...)``     - vtkCellProjectionMapper or a VTK mapper
* ``make_render_window(...)``    - offscreen window + renderer
* ``setup_camera(...)``          - azimuth/elevation/roll/zoom/parallel
* ``render_frames(...)``, ``save_png(...)``

The colour presets live in ``colormaps.json`` next to this file, in
ParaView's preset format; they are a subset of ParaView's
``Remoting/Views/ColorMaps.json`` (BSD-3-Clause, Kitware). The 256-entry
"Viridis"/"Inferno (matplotlib)" tables are the CC0 BIDS colormaps and
"Turbo" is Google's (Apache-2.0), exactly as ParaView ships them.
"""

import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import vtk
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING

HERE = Path(__file__).resolve().parent
PRESETS_FILE = HERE / "colormaps.json"


def _default_data(name="mni152_t1_3mm.vtu"):
    """The bundled brain: in the package's data/ when built or installed, in
    the checkout's Data/ when this file is read from the source tree."""
    for candidate in (HERE / "data" / name, HERE.parents[1] / "Data" / name):
        if candidate.is_file():
            return candidate
    return HERE / "data" / name


DEFAULT_DATA = _default_data()

MAPPERS = ("cellprojection", "raycast", "projected", "zsweep")
BACKENDS = ("auto", "serial", "openmp", "cuda")      # BACKEND_AUTO..BACKEND_CUDA
INTEGRATIONS = ("exact", "sampled")                  # INTEGRATION_EXACT/SAMPLED
DEFAULT_COLORMAP = "Cool to Warm"

# Scene defaults for options left unset. GENERIC_SCENE: VTK's default view,
# ParaView's default colour map, a linear opacity ramp over the range.
# BRAIN_SCENE (the bundled MNI152 T1: edge/CSF dark, grey matter ~150-180,
# white matter ~200-235): grey scale, transparent below 37 % of the range
# so the voxel-staircase boundary shell vanishes and the cortex reads as a
# smooth surface, seen from the left, slightly anterior and above.
GENERIC_SCENE = {"colormap": DEFAULT_COLORMAP, "opacity": None,
                 "azimuth": 0.0, "elevation": 0.0, "zoom": 1.0}
BRAIN_SCENE = {"colormap": "Grayscale", "opacity": "0%:0,37%:0,100%:1",
               "azimuth": -130.0, "elevation": -70.0, "zoom": 1.35}
SCENES = {"generic": GENERIC_SCENE, "brain": BRAIN_SCENE}


class SceneError(RuntimeError):
    """A user-facing error: bad file, bad option, missing module."""


# --------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------

XML_SUFFIXES = {".vtu", ".pvtu", ".vti", ".pvti", ".vts", ".pvts", ".vtr",
                ".pvtr", ".vtp", ".pvtp", ".vtm", ".vtmb"}
EXODUS_SUFFIXES = {".ex2", ".exo", ".e", ".g", ".exii"}


def _exodus_reader(path):
    reader = vtk.vtkExodusIIReader()
    reader.SetFileName(str(path))
    reader.UpdateInformation()
    for kind in (vtk.vtkExodusIIReader.NODAL, vtk.vtkExodusIIReader.ELEM_BLOCK):
        reader.SetAllArrayStatus(kind, 1)
    return reader


def _make_reader(path):
    suffix = path.suffix.lower()
    if suffix in XML_SUFFIXES:
        reader = vtk.vtkXMLGenericDataObjectReader()
    elif suffix == ".vtk":
        reader = vtk.vtkDataSetReader()
        reader.ReadAllScalarsOn()
        reader.ReadAllFieldsOn()
    elif suffix in EXODUS_SUFFIXES:
        return _exodus_reader(path)
    else:
        raise SceneError(f"{path}: unsupported file type '{suffix}'")
    reader.SetFileName(str(path))
    return reader


def _merge_blocks(data):
    """Append all leaf datasets of a composite dataset into one grid."""
    append = vtk.vtkAppendFilter()
    append.MergePointsOn()
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        append.AddInputData(it.GetCurrentDataObject())
        it.GoToNextItem()
    append.Update()
    return append.GetOutput()


def _is_tetrahedral(grid):
    return (isinstance(grid, vtk.vtkUnstructuredGrid) and grid.GetNumberOfCells() > 0
            and grid.IsHomogeneous() and grid.GetCellType(0) == vtk.VTK_TETRA)


def ensure_tetrahedra(data):
    """Return a vtkUnstructuredGrid of tetrahedra for any vtkDataSet."""
    if isinstance(data, vtk.vtkCompositeDataSet):
        data = _merge_blocks(data)
    if _is_tetrahedral(data):
        return data
    tets = vtk.vtkDataSetTriangleFilter()
    tets.SetInputData(data)
    tets.TetrahedraOnlyOn()
    tets.Update()
    return tets.GetOutput()


def load_grid(path):
    """Read a mesh file and return it as a tetrahedral vtkUnstructuredGrid."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"{path}: no such file")
    reader = _make_reader(path)
    reader.Update()
    data = reader.GetOutputDataObject(0)
    if data is None:
        raise SceneError(f"{path}: the reader produced no data")
    grid = ensure_tetrahedra(data)
    if grid.GetNumberOfCells() == 0:
        raise SceneError(f"{path}: contains no 3D cells to volume render")
    return grid


# --------------------------------------------------------------------------
# Scalars
# --------------------------------------------------------------------------

@dataclass
class Scalars:
    name: str
    cell: bool            # True: cell data, False: point data
    range: tuple

    @property
    def association(self):
        return "cell" if self.cell else "point"


def _usable(array):
    return (array is not None and isinstance(array, vtk.vtkDataArray)
            and array.GetNumberOfComponents() == 1 and array.GetName()
            and not array.GetName().startswith("vtk"))


def _first_usable(attributes):
    active = attributes.GetScalars()
    if _usable(active):
        return active
    for i in range(attributes.GetNumberOfArrays()):
        if _usable(attributes.GetArray(i)):
            return attributes.GetArray(i)
    return None


def _array_names(grid):
    def names(attrs):
        return [attrs.GetArrayName(i) for i in range(attrs.GetNumberOfArrays())]
    return f"point arrays {names(grid.GetPointData())}, cell arrays {names(grid.GetCellData())}"


def _find_array(grid, name, cell):
    sources = [(True, grid.GetCellData())] if cell else \
        [(False, grid.GetPointData()), (True, grid.GetCellData())]
    for is_cell, attrs in sources:
        if name is None:
            array = _first_usable(attrs)
        else:
            array = attrs.GetArray(name)
        if array is not None:
            return is_cell, array
    wanted = f"array '{name}'" if name else "a numeric one-component array"
    where = "cell data" if cell else "point or cell data"
    raise SceneError(f"no {wanted} in {where}; the mesh has {_array_names(grid)}")


def pick_scalars(grid, name=None, cell=False):
    """Choose the array to render: --array NAME, else the active point
    scalars, else the first numeric point array, else the same for cells."""
    is_cell, array = _find_array(grid, name, cell)
    lo, hi = array.GetRange(0)
    return Scalars(array.GetName(), is_cell, (lo, hi if hi > lo else lo + 1.0))


# --------------------------------------------------------------------------
# Colour map and opacity
# --------------------------------------------------------------------------

def load_presets(path=PRESETS_FILE):
    """Return {name: preset} for every preset in a ParaView-format JSON."""
    with open(path) as f:
        data = json.load(f)
    data = data if isinstance(data, list) else [data]
    return {p.get("Name", f"preset {i}"): p for i, p in enumerate(data)}


def preset_names():
    return list(load_presets())


def _preset_from_file(path):
    """A JSON file holding a ParaView preset (or a list of them; the first
    with RGBPoints is used) or a bare flat RGBPoints list [x,r,g,b,...]."""
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as exc:
        raise SceneError(f"cannot read colour map {path}: {exc}") from None
    if isinstance(data, list) and data and isinstance(data[0], (int, float)):
        return {"Name": Path(path).name, "ColorSpace": "RGB", "RGBPoints": data}
    for preset in (data if isinstance(data, list) else [data]):
        if isinstance(preset, dict) and preset.get("RGBPoints"):
            return preset
    raise SceneError(f"{path}: no RGBPoints found")


def load_colormap(spec=None):
    """Preset name (case-insensitive) or path to a JSON file -> preset dict."""
    spec = spec or DEFAULT_COLORMAP
    if Path(spec).suffix.lower() == ".json" or Path(spec).is_file():
        return _preset_from_file(spec)
    presets = {k.lower(): v for k, v in load_presets().items()}
    aliases = {"viridis": "viridis (matplotlib)", "inferno": "inferno (matplotlib)",
               "gray": "grayscale", "grey": "grayscale", "coolwarm": "cool to warm"}
    key = aliases.get(spec.lower(), spec.lower())
    if key not in presets:
        raise SceneError(f"unknown colour map '{spec}'; known: {', '.join(preset_names())}")
    return presets[key]


def _pairs(flat, stride):
    return [(float(flat[i]), float(flat[i + 1])) for i in range(0, len(flat) - 1, stride)]


def _opacity_from_json(data):
    if isinstance(data, dict):          # ParaView preset: Points = x, a, mid, sharp
        if "Points" not in data:
            raise SceneError("opacity JSON object has no 'Points'")
        return _pairs(data["Points"], 4)
    if data and isinstance(data[0], (list, tuple)):   # [[s, a], ...]
        return [(float(s), float(a)) for s, a in data]
    return _pairs(data, 2)                              # [s0, a0, s1, a1, ...]


def _scalar(text, srange):
    """A scalar in data units, or 'P%' meaning P percent of the range."""
    text = text.strip()
    if text.endswith("%"):
        return srange[0] + float(text[:-1]) / 100.0 * (srange[1] - srange[0])
    return float(text)


def _opacity_from_text(spec, srange):
    points = []
    for item in spec.split(","):
        s, a = item.split(":")
        points.append((_scalar(s, srange), float(a)))
    return points


def parse_opacity(spec, srange=(0.0, 1.0)):
    """'s0:a0,s1:a1,...' (data units, or 'P%' of srange) or a JSON file
    -> sorted [(s, a)]; None -> None."""
    if spec is None:
        return None
    try:
        if Path(spec).suffix.lower() == ".json" or Path(spec).is_file():
            with open(spec) as f:
                points = _opacity_from_json(json.load(f))
        else:
            points = _opacity_from_text(spec, srange)
    except (OSError, ValueError, TypeError, KeyError) as exc:
        raise SceneError(f"bad opacity '{spec}': {exc} (expected s0:a0,s1:a1,...)") from None
    if not points:
        raise SceneError(f"bad opacity '{spec}': expected s0:a0,s1:a1,...")
    bad = [p for p in points if not (math.isfinite(p[0]) and math.isfinite(p[1]))]
    if bad:
        raise SceneError(f"bad opacity '{spec}': non-finite value in {bad[0]}")
    return sorted(points)


def default_opacity(srange, max_alpha=1.0):
    """Linear ramp from transparent at the minimum to max_alpha at the maximum."""
    return [(srange[0], 0.0), (srange[1], max_alpha)]


def _color_space(ctf, name):
    setters = {"rgb": ctf.SetColorSpaceToRGB, "hsv": ctf.SetColorSpaceToHSV,
               "lab": ctf.SetColorSpaceToLab, "diverging": ctf.SetColorSpaceToDiverging,
               "cielab": ctf.SetColorSpaceToLab, "step": ctf.SetColorSpaceToStep}
    setters.get(str(name).lower(), ctf.SetColorSpaceToRGB)()


def _rescaler(preset, srange):
    """Map the preset's own x range (of RGBPoints) linearly onto srange."""
    xs = preset["RGBPoints"][0::4]
    x0, x1 = min(xs), max(xs)
    scale = (srange[1] - srange[0]) / ((x1 - x0) or 1.0)
    return lambda x: srange[0] + (x - x0) * scale


def preset_ctf(preset, srange):
    """The preset's colour function with its nodes rescaled onto srange."""
    points, rescale = preset["RGBPoints"], _rescaler(preset, srange)
    ctf = vtk.vtkColorTransferFunction()
    _color_space(ctf, preset.get("ColorSpace", "RGB"))
    for i in range(0, len(points) - 3, 4):
        ctf.AddRGBPoint(rescale(points[i]), *points[i + 1:i + 4])
    return ctf


def preset_opacity(preset, srange):
    """A ParaView preset's own opacity ("Points": x, a, mid, sharp), rescaled
    like its colours; None if it has none."""
    if not preset.get("Points"):
        return None
    rescale = _rescaler(preset, srange)
    return [(rescale(x), a) for x, a in _pairs(preset["Points"], 4)]


def _node_scalars(ctf):
    node = [0.0] * 6
    xs = []
    for i in range(ctf.GetSize()):
        ctf.GetNodeValue(i, node)
        xs.append(node[0])
    return xs


def _merged_scalars(ctf, opacity, srange):
    xs = sorted(set(_node_scalars(ctf)) | {s for s, _ in opacity})
    tol = 1e-9 * (srange[1] - srange[0])
    return [x for i, x in enumerate(xs) if i == 0 or x - xs[i - 1] > tol]


def matched_functions(preset, opacity, srange):
    """Colour and opacity functions whose nodes sit at the same scalars.

    VTK's unstructured ray-cast linear integrator ignores opacity nodes that
    are not also colour nodes, so both functions get a node at every scalar
    where either has one (colour sampled from the preset, opacity linearly
    interpolated), which leaves both functions unchanged.
    """
    source = preset_ctf(preset, srange)
    ramp = vtk.vtkPiecewiseFunction()
    for s, a in opacity:
        ramp.AddPoint(s, a)
    ctf, otf = vtk.vtkColorTransferFunction(), vtk.vtkPiecewiseFunction()
    ctf.SetColorSpace(source.GetColorSpace())
    for x in _merged_scalars(source, opacity, srange):
        ctf.AddRGBPoint(x, *source.GetColor(x))
        otf.AddPoint(x, ramp.GetValue(x))
    return ctf, otf


def make_property(preset, opacity, srange, unit_distance):
    """vtkVolumeProperty: colour preset + opacity [(s, a)] over srange.
    Without opacity: the preset's own "Points" if any, else default_opacity."""
    opacity = opacity or preset_opacity(preset, srange) or default_opacity(srange)
    ctf, otf = matched_functions(preset, opacity, srange)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(unit_distance)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    return prop


def default_unit_distance(grid, fraction=0.01):
    """ScalarOpacityUnitDistance default: 1/100 of the mesh bounding-box diagonal."""
    return fraction * (grid.GetLength() or 1.0)


# --------------------------------------------------------------------------
# Mappers
# --------------------------------------------------------------------------

def import_cellprojection():
    """Import vtkCellProjectionMapper, or say why it cannot be."""
    try:
        from cellprojection.vtkCellProjectionMapper import vtkCellProjectionMapper
        return vtkCellProjectionMapper
    except ImportError as exc:
        raise SceneError(
            f"cannot import cellprojection.vtkCellProjectionMapper ({exc}).\n"
            f"Install the package (pip install .) or build the project and put "
            f"<build>/lib/python3/dist-packages on PYTHONPATH, or use "
            f"--mapper raycast|projected|zsweep.") from exc


def _cellprojection_mapper(backend, integration, samples, threads):
    cls = import_cellprojection()
    mapper = cls()
    mapper.SetBackend(BACKENDS.index(backend))
    mapper.SetIntegration(INTEGRATIONS.index(integration))
    if samples:
        mapper.SetNumberOfSamples(samples)
    if threads:
        mapper.SetNumberOfThreads(threads)
    return mapper


def _vtk_mapper(name, threads):
    if name == "projected":
        return vtk.vtkProjectedTetrahedraMapper()
    mapper = (vtk.vtkUnstructuredGridVolumeRayCastMapper() if name == "raycast"
              else vtk.vtkUnstructuredGridVolumeZSweepMapper())
    mapper.SetRayIntegrator(vtk.vtkUnstructuredGridLinearRayIntegrator())
    mapper.AutoAdjustSampleDistancesOff()     # full resolution, every frame
    mapper.SetImageSampleDistance(1.0)
    if name == "raycast" and threads:
        mapper.SetNumberOfThreads(threads)
    return mapper


def make_mapper(name="cellprojection", scalars=None, backend="auto",
                integration="exact", samples=None, threads=None):
    """Create a volume mapper by name (see MAPPERS) and select the scalars."""
    if name not in MAPPERS:
        raise SceneError(f"unknown mapper '{name}'; choose from {', '.join(MAPPERS)}")
    if name == "cellprojection":
        mapper = _cellprojection_mapper(backend, integration, samples, threads)
    else:
        mapper = _vtk_mapper(name, threads)
    if scalars is not None:
        if scalars.cell:
            mapper.SetScalarModeToUseCellFieldData()
        else:
            mapper.SetScalarModeToUsePointFieldData()
        mapper.SelectScalarArray(scalars.name)
    return mapper


# --------------------------------------------------------------------------
# Window, camera, output
# --------------------------------------------------------------------------

def make_volume(mapper, prop):
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    return volume


def make_render_window(size=(800, 800), background=(0.0, 0.0, 0.0), offscreen=True):
    """Return (render_window, renderer), offscreen by default."""
    renderer = vtk.vtkRenderer()
    renderer.SetBackground(*background)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1 if offscreen else 0)
    window.SetMultiSamples(0)
    window.SetSize(*size)
    window.AddRenderer(renderer)
    return window, renderer


def setup_camera(renderer, azimuth=0.0, elevation=0.0, roll=0.0, zoom=1.0, parallel=False):
    """Start from VTK's default view (looking down -z, +y up), then orbit."""
    camera = renderer.GetActiveCamera()
    camera.SetParallelProjection(bool(parallel))
    renderer.ResetCamera()
    camera.Elevation(elevation)
    camera.OrthogonalizeViewUp()
    camera.Azimuth(azimuth)
    camera.Roll(roll)
    renderer.ResetCamera()
    camera.Zoom(zoom)
    renderer.ResetCameraClippingRange()
    return camera


def render_frames(window, frames=1):
    """Render `frames` times; return the wall time of each frame in seconds."""
    times = []
    for _ in range(max(1, frames)):
        start = time.perf_counter()
        window.Render()
        times.append(time.perf_counter() - start)
    return times


class ErrorCollector:
    """Collects the error messages of VTK objects while in a with block (the
    window's volume mappers, or the objects given), instead of VTK printing
    them; raise_first turns the first into a SceneError."""

    def __init__(self, *objects):
        self.objects = []
        for o in objects:
            if isinstance(o, vtk.vtkRenderWindow):
                for ren in _renderers(o):
                    self.objects += [v.GetMapper() for v in _volumes(ren) if v.GetMapper()]
            else:
                self.objects.append(o)
        self.messages = []
        self._tags = []

    def __enter__(self):
        @calldata_type(VTK_STRING)
        def on_error(_obj, _event, message):
            self.messages.append(" ".join(str(message).split()))
        self._callback = on_error
        self._tags = [(o, o.AddObserver("ErrorEvent", on_error)) for o in self.objects]
        return self

    def __exit__(self, *exc):
        for o, tag in self._tags:
            o.RemoveObserver(tag)
        return False

    def raise_first(self, what):
        if self.messages:
            # VTK's message starts with where it was raised; keep what it says.
            text = self.messages[0].split(": ", 1)[-1] if ": " in self.messages[0] else self.messages[0]
            raise SceneError(f"{what}: {text}")


def _renderers(window):
    rens = window.GetRenderers()
    return [rens.GetItemAsObject(i) for i in range(rens.GetNumberOfItems())]


def _volumes(renderer):
    vols = renderer.GetVolumes()
    return [vols.GetItemAsObject(i) for i in range(vols.GetNumberOfItems())]


def check_writable(path):
    """SceneError (one line) unless a file can be written at path."""
    path = Path(path)
    blocked = next((p for p in path.parents if p.exists() and not p.is_dir()), None)
    if blocked is not None:
        raise SceneError(f"cannot write {path}: {blocked} is not a folder")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SceneError(f"cannot write {path}: {exc.strerror} ({path.parent})") from None
    if path.is_dir():
        raise SceneError(f"cannot write {path}: it is a directory")
    target = path if path.exists() else path.parent
    if not os.access(target, os.W_OK):
        raise SceneError(f"cannot write {path}: permission denied")


def make_plane(nx, ny, nz, d):
    """vtkPlane keeping the points x with n.x >= d (VTK keeps the side the
    normal points to)."""
    plane = vtk.vtkPlane()
    plane.SetNormal(nx, ny, nz)
    k = d / (nx * nx + ny * ny + nz * nz)
    plane.SetOrigin(k * nx, k * ny, k * nz)
    return plane


def check_drawn(window):
    """SceneError when a cellprojection volume that should show drew nothing:
    no intersection records although its opacity is positive somewhere."""
    for ren in _renderers(window):
        for vol in _volumes(ren):
            mapper = vol.GetMapper()
            if not (mapper and mapper.IsA("vtkCellProjectionMapper")):
                continue
            otf = vol.GetProperty().GetScalarOpacity()
            node = [0.0] * 4
            visible = False
            for i in range(otf.GetSize()):
                otf.GetNodeValue(i, node)
                visible = visible or node[1] > 0
            if not visible or mapper.GetNumberOfIntersectionRecords():
                continue
            # Clipping planes may rightly leave nothing (said, not an error).
            if mapper.GetNumberOfClippingPlanes():
                print("warning: the clipping planes leave nothing of the volume to draw",
                      file=sys.stderr)
                continue
            raise SceneError("nothing was drawn: the volume gave no intersection records "
                             "(is the camera looking at the data?)")


def scene_window(grid, values, backend="auto", size=(800, 800)):
    """The cellprojection volume of grid with a scene's values (SCENES: colour
    map, opacity, camera), its unit distance the default; returns (window,
    renderer, mapper, camera), not yet rendered."""
    scalars = pick_scalars(grid, None, False)
    prop = make_property(load_colormap(values["colormap"]),
                         parse_opacity(values["opacity"], scalars.range),
                         scalars.range, default_unit_distance(grid))
    mapper = make_mapper("cellprojection", scalars, backend)
    mapper.SetInputData(grid)
    window, renderer = make_render_window(size)
    renderer.AddVolume(make_volume(mapper, prop))
    camera = setup_camera(renderer, values["azimuth"], values["elevation"], 0.0, values["zoom"])
    return window, renderer, mapper, camera


def grab(window):
    """The window's RGB pixels (back buffer) as a vtkImageData of its own."""
    grabber = vtk.vtkWindowToImageFilter()
    grabber.SetInput(window)
    grabber.SetInputBufferTypeToRGB()
    grabber.ReadFrontBufferOff()
    grabber.Update()
    image = vtk.vtkImageData()
    image.DeepCopy(grabber.GetOutput())
    return image


def save_png(window, path):
    check_writable(path)
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(grab(window))
    with ErrorCollector(writer) as errors:
        writer.Write()
    errors.raise_first(f"cannot write {path}")
