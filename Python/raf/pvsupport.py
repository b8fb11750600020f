"""The RayAttenuation filter driven from ParaView's Python (pvpython, pvbatch, Catalyst).

Importing this module needs ``paraview``; the rest of the ``raf`` package does not. It holds
what every ParaView-side producer of stores does the same way: find and load the plugin, turn
transfer functions into proxies, configure the filter from plain settings, run it with its VTK
errors turned into :class:`RafError`, and turn its output image into the arrays and metadata
of a store entry (rows flipped to the store's top-to-bottom order, ``docs/conventions.md``
item 7).
"""

import contextlib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import layout, options, outputfields
from .errors import RafError

#: Values of the filter's CompositeStrategy and BoundaryExchange properties, by index.
COMPOSITING = options.KEYS["compositing"]["choices"]  # the filter's enumeration order
EXCHANGE = options.KEYS["boundary_exchange"]["choices"]

#: Where the build puts the plugin, relative to the source tree holding ``Python/raf``.
_BUILD_PLUGIN = Path("build") / "lib" / "paraview-plugins" / "RAF" / "RAF.so"

#: Written by ``cmake --install`` into the installed package: where the plugin was installed,
#: relative to the package's folder (so that a moved installation still finds it).
_INSTALL_LAYOUT = "install_layout.json"


def _installed_plugin(package_dir):
    """The plugin of the installation holding this package, or None outside an installation."""
    try:
        layout_doc = json.loads((package_dir / _INSTALL_LAYOUT).read_text())
    except (OSError, ValueError):
        return None
    plugin = layout_doc.get("plugin") if isinstance(layout_doc, dict) else None
    return (package_dir / plugin).resolve() if isinstance(plugin, str) and plugin else None


def plugin_path():
    """The RAF plugin library: ``$RAF_PLUGIN`` if set, else the plugin of the installation this
    package was installed with (``<prefix>/lib/paraview-plugins/RAF/RAF.so``), else the build
    tree beside this package in the source tree."""
    env = os.environ.get("RAF_PLUGIN")
    candidates = [Path(env)] if env else []
    here = Path(__file__).resolve().parent
    installed = _installed_plugin(here)
    if installed is not None:
        candidates.append(installed)
    candidates.append(here.parents[1] / _BUILD_PLUGIN)
    for c in candidates:
        if c.is_file():
            return str(c)
    raise RafError("cannot find the RAF ParaView plugin (looked at %s); build the project, "
                   "install it with cmake --install, or set RAF_PLUGIN to the path of RAF.so"
                   % ", ".join(map(str, candidates)))


def load_plugin(namespace=None):
    """Load the plugin (once) on every process, defining ``RayAttenuationFunction`` in
    ``namespace`` when given, as ``LoadPlugin(path, ns=globals())`` does."""
    from paraview import simple

    path = plugin_path()
    simple.LoadPlugin(path, remote=False, ns=namespace)
    from paraview import servermanager
    if servermanager.ActiveConnection and servermanager.ActiveConnection.IsRemote():
        simple.LoadPlugin(path, remote=True, ns=namespace)
    return path


def new_filter(input_proxy):
    """A RayAttenuation filter proxy on ``input_proxy``."""
    from paraview import servermanager
    return servermanager.filters.RayAttenuationFunction(Input=input_proxy)


def opacity_proxy(nodes):
    """A ``piecewise_functions`` proxy from (x, a) points or (x, a, midpoint, sharpness) nodes."""
    from paraview import servermanager
    defaults = [None, None, 0.5, 0.0]  # midpoint 0.5, sharpness 0: exactly piecewise linear
    flat = []
    for n in nodes:
        n = [float(v) for v in n][:4]
        flat += n + defaults[len(n):]
    p = servermanager.piecewise_functions.PiecewiseFunction()
    p.Points = flat
    return p


def color_proxy(rgb_points):
    """A ``lookup_tables`` proxy interpolating (x, r, g, b) points linearly in RGB, as the Python
    package evaluates colour presets."""
    from paraview import servermanager
    lut = servermanager.rendering.PVLookupTable()
    lut.ColorSpace = "RGB"
    lut.RGBPoints = [float(v) for p in rgb_points for v in p[:4]]
    return lut


@dataclass
class FilterSettings:
    """Plain settings of one RAF (or DVR) run; ``None`` means the filter's default."""

    array: str = None
    component: int = 0          # -1 = magnitude
    bins: int = 16
    size: tuple = (512, 512)
    scalar_range: tuple = None  # None = automatic (global finite range)
    camera: dict = None         # VTK camera fields as in the conventions; None = default view
    azimuth: float = 0.0
    elevation: float = 0.0
    zoom: float = 1.0
    parallel: bool = False
    sample_distance: float = 0.0  # 0 = half the smallest spacing
    unit_distance: float = 1.0
    opacity_nodes: list = None  # None = linear ramp over the range
    channels: tuple = ()        # of "depth_moment", "optical_depth", "optical_depth_moments"
    threads: int = 0
    bin_opacity_scale: list = None  # one factor >= 0 per bin (contract section 9), or None
    compositing: str = "2-3 swap"   # or "direct send", "gather" (MPI runs)
    boundary_exchange: str = "automatic"  # or "off", "on"
    max_samples_per_ray: float = 1e6  # refuse rays that could take more samples (bounded work)
    depth_layers: int = 1       # interval RAFs of L per-pixel depth intervals besides the RAF (1 = none)
    extra: dict = field(default_factory=dict)


def configure(f, s, opacity=None):
    """Set the properties of filter proxy ``f`` from :class:`FilterSettings` ``s``.
    ``opacity`` is a piecewise-function proxy to share between filters (made from
    ``s.opacity_nodes`` when not given)."""
    if s.array:
        f.Scalars = ["POINTS", s.array]  # the XML label of SelectInputScalars
    f.Component = int(s.component)
    f.NumberOfBins = int(s.bins)
    f.ImageSize = [int(s.size[0]), int(s.size[1])]
    if s.scalar_range is not None:
        f.UseCustomRange = 1
        f.ScalarRange = [float(s.scalar_range[0]), float(s.scalar_range[1])]
    else:
        f.UseCustomRange = 0
    if s.camera is not None:
        c = s.camera
        f.CameraMode = 1
        f.Position = list(map(float, c["position"]))
        f.FocalPoint = list(map(float, c["focal_point"]))
        f.ViewUp = list(map(float, c["view_up"]))
        f.ViewAngle = float(c.get("view_angle", 30.0))
        f.ParallelProjection = 1 if c.get("parallel_projection", False) else 0
        f.ParallelScale = float(c.get("parallel_scale", 1.0))
    else:
        f.CameraMode = 0
        f.Azimuth = float(s.azimuth)
        f.Elevation = float(s.elevation)
        f.Zoom = float(s.zoom)
        f.ParallelProjection = 1 if s.parallel else 0
    f.SampleDistance = float(s.sample_distance)
    f.OpacityUnitDistance = float(s.unit_distance)
    # Scripts say what they want: the functions given here (or the defaults), never the session's
    # colour maps, which the filter would otherwise follow as the GUI does.
    f.TransferFunctionMode = "Explicit"
    if opacity is None and s.opacity_nodes is not None:
        opacity = opacity_proxy(s.opacity_nodes)
    if opacity is not None:
        f.OpacityFunction = opacity
    f.ComputeDepthMoment = 1 if "depth_moment" in s.channels else 0
    moments = "optical_depth_moments" in s.channels
    f.ComputeOpticalDepth = 1 if "optical_depth" in s.channels or moments else 0
    if moments or "ComputeOpticalDepthMoments" in f.ListProperties():
        f.ComputeOpticalDepthMoments = 1 if moments else 0
    f.NumberOfThreads = int(s.threads)
    f.BinOpacityScales = [float(x) for x in (s.bin_opacity_scale or [])]
    f.CompositeStrategy = COMPOSITING.index(s.compositing)
    f.BoundaryExchange = EXCHANGE.index(s.boundary_exchange)
    f.MaximumSamplesPerRay = float(s.max_samples_per_ray)
    f.DepthLayers = int(s.depth_layers)
    return opacity


def input_kind(info):
    """How the RayAttenuation filter takes a dataset, from its ``vtkPVDataInformation`` (what
    ``proxy.GetDataInformation().DataInformation`` holds), by the filter's own rule
    (``vtkRayAttenuationFunction::CollectPieces``):

    - ``"image"``: image data, or a composite whose leaves are all image data: used as it is;
    - ``"points"``: polydata, a point cloud: interpolated onto image data with the Gaussian
      kernel (docs/gui.md, "Inputs that are not image data");
    - ``"grid"``: any other dataset (unstructured, rectilinear, structured grids), AMR, and
      composites of datasets: resampled with ``vtkPResampleToImage``;
    - ``"composite points"``: a composite holding polydata leaves, which the filter would
      probe for cells they do not have;
    - ``None``: no dataset at all (a table, a hyper tree grid, ...).
    """
    from vtkmodules.vtkCommonDataModel import vtkDataObjectTypes as types

    def isa(type_id, name):
        return type_id >= 0 and bool(types.TypeIdIsA(type_id, types.GetTypeIdFromClassName(name)))

    if not info.IsCompositeDataSet():
        t = info.GetDataSetType()
        if isa(t, "vtkImageData"):
            return "image"
        if isa(t, "vtkPolyData"):
            return "points"
        return "grid" if isa(t, "vtkDataSet") else None
    if isa(info.GetCompositeDataSetType(), "vtkUniformGridAMR"):
        return "grid"
    leaves = [t for t in info.GetUniqueBlockTypes() if isa(t, "vtkDataSet")]
    if not leaves:
        return None
    if all(isa(t, "vtkImageData") for t in leaves):
        return "image"
    if any(isa(t, "vtkPolyData") for t in leaves):
        return "composite points"
    return "grid"


class VtkErrors:
    """Collects the VTK error messages of a proxy's object, so that a failed update becomes a
    :class:`RafError` carrying the filter's own words instead of a log line and an empty image."""

    def __init__(self, proxy):
        from vtkmodules.util.misc import calldata_type
        from vtkmodules.util.vtkConstants import VTK_STRING

        self.messages = []

        @calldata_type(VTK_STRING)
        def on_error(_obj, _event, message):
            text = str(message).strip()
            # "ERROR: In file, line N\nvtkClass (0x...): what" -> "what"
            last = text.splitlines()[-1] if text else text
            self.messages.append(last.split("): ", 1)[-1])

        self._callback = on_error
        self._object = proxy.GetClientSideObject()
        self._tag = self._object.AddObserver("ErrorEvent", on_error)

    def check(self, what):
        if self.messages:
            msg = "; ".join(dict.fromkeys(self.messages))
            self.messages.clear()
            raise RafError("%s: %s" % (what, msg))

    def close(self):
        self._object.RemoveObserver(self._tag)


class CapturedVtkOutput:
    """What VTK printed while a :func:`captured_vtk_output` block ran."""

    def __init__(self, window=None):
        self.window = window
        self._text = ""

    @property
    def text(self):
        """Everything captured so far."""
        return self.window.GetOutput() if self.window is not None else self._text

    @property
    def errors(self):
        """The messages of VTK's ERROR reports, without their "In file, line" headers."""
        out = []
        for block in self.text.split("ERROR: ")[1:]:
            lines = [ln for ln in block.splitlines()[1:] if ln.strip()]
            if lines:
                out.append(lines[0].split("): ", 1)[-1].strip())
        return list(dict.fromkeys(out))


@contextlib.contextmanager
def captured_vtk_output():
    """Collect VTK's error and warning text instead of printing it while the block runs, so
    that a failure becomes one line of the caller's instead of log lines before it."""
    from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow

    previous = vtkOutputWindow.GetInstance()
    previous.Register(None)
    cutoff = vtkLogger.GetCurrentVerbosityCutoff()
    window = vtkStringOutputWindow()
    captured = CapturedVtkOutput(window)
    vtkOutputWindow.SetInstance(window)
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    try:
        yield captured
    finally:
        captured._text, captured.window = window.GetOutput(), None
        vtkOutputWindow.SetInstance(previous)
        previous.UnRegister(None)
        vtkLogger.SetStderrVerbosity(cutoff)


def _image_array(pd, name, width, height, components, planar=False):
    """Point array ``name`` as (H, W, components), or (H, W) when ``planar`` (transmittance);
    a one-bin RAF keeps its bin axis, (H, W, 1)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    a = pd.GetArray(name)
    if a is None:
        return None
    v = vtk_to_numpy(a).reshape(height, width, components)
    # VTK rows run bottom to top (conventions item 7); stores keep row 0 at the top.
    v = np.ascontiguousarray(v[::-1], dtype=np.float32)
    return v[..., 0] if planar else v


def fetch_result(f, time=None):
    """Update filter proxy ``f`` (at ``time``) and bring its output image to this process.

    Returns a dict: ``attenuation`` (H, W, N) or ``rgb`` (H, W, 3), ``transmittance`` (H, W),
    optional ``depth_moment``/``optical_depth``, and the metadata the filter reports (``range``,
    ``camera``, ``sample_distance``, ``unit_distance``, ``opacity``, ``timings``).
    """
    from paraview import servermanager

    errors = VtkErrors(f)
    try:
        if time is None:
            f.UpdatePipeline()
        else:
            f.UpdatePipeline(time)
        errors.check("RayAttenuation filter")
        # Every process holds some rows of the composited image: gather them here and join
        # them (vtkRAFImageMerge, from the plugin) into one image.
        reducer = servermanager.filters.ReductionFilter(Input=f)
        reducer.PostGatherHelperName = "vtkRAFImageMerge"
        try:
            reducer.UpdatePipeline() if time is None else reducer.UpdatePipeline(time)
            image = servermanager.Fetch(reducer, 0)
        finally:
            from paraview import simple
            simple.Delete(reducer)
        errors.check("RayAttenuation filter")
    finally:
        errors.close()
    return image_result(image)


def image_result(image):
    """The arrays and metadata of the filter's whole output image (a ``vtkImageData`` holding
    every row), as :func:`fetch_result` returns them."""
    if image is None or image.GetNumberOfPoints() == 0:
        raise RafError("RayAttenuation filter: produced no image (see the errors above)")
    dims = image.GetDimensions()
    width, height = dims[0], dims[1]
    pd, fd = image.GetPointData(), image.GetFieldData()
    fields = outputfields.read_output_fields(
        fd, required=("raf_bins", "raf_range", "raf_camera", "raf_sampling", "raf_timings",
                      "raf_samples", "raf_threads", "raf_compositing", "raf_opacity"))
    if fields["raf_row_order"] != "bottom_to_top":
        raise RafError("RayAttenuation filter: unexpected row order in its output")
    out = {}
    bins = int(fields["raf_bins"]["bins"])
    per_bin = [(n, bins) for n in ("attenuation",) + layout.OPTIONAL_PAYLOADS]
    for name, comps in per_bin + [("rgb", 3), ("transmittance", 1)]:
        a = _image_array(pd, name, width, height, comps, planar=name == "transmittance")
        if a is not None:
            out[name] = a
    # Depth layers (the filter's DepthLayers > 1): one dict of arrays per layer, front first.
    boundaries = fields.get("raf_layer_boundaries")
    if boundaries:
        layers = []
        for l in range(len(boundaries) - 1):
            prefix = "layer_%02d_" % l
            layer = {}
            for name, comps in per_bin + [("transmittance", 1)]:
                a = _image_array(pd, prefix + name, width, height, comps,
                                 planar=name == "transmittance")
                if a is not None:
                    layer[name] = a
            layers.append(layer)
        out["layers"] = layers
    out["meta"] = dict(size=[width, height], bins=bins, **outputfields.result_meta(fields))
    return out


def check_camera(c, where):
    """Validate a camera object (the conventions' VTK fields) before any work; returns it with
    defaults filled in. Errors name ``where`` and the field."""
    if not isinstance(c, dict):
        raise RafError("%s: a camera must be a JSON object, got %r" % (where, type(c).__name__))
    out = {}
    for key in ("position", "focal_point", "view_up"):
        v = c.get(key)
        if (not isinstance(v, list) or len(v) != 3
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                           and math.isfinite(x) for x in v)):
            raise RafError("%s: camera %r must be 3 finite numbers, got %r" % (where, key, v))
        out[key] = [float(x) for x in v]
    angle = c.get("view_angle", 30.0)
    if not isinstance(angle, (int, float)) or not 0.0 < angle < 180.0:
        raise RafError("%s: camera 'view_angle' must lie strictly between 0 and 180 degrees, "
                       "got %r" % (where, angle))
    parallel = c.get("parallel_projection", False)
    if not isinstance(parallel, bool):
        raise RafError("%s: camera 'parallel_projection' must be true or false, got %r"
                       % (where, parallel))
    scale = c.get("parallel_scale", 1.0)
    if not isinstance(scale, (int, float)) or not (scale > 0 and math.isfinite(scale)):
        raise RafError("%s: camera 'parallel_scale' must be a positive number, got %r"
                       % (where, scale))
    d = np.subtract(out["focal_point"], out["position"])
    if not np.linalg.norm(d) > 0:
        raise RafError("%s: camera position equals the focal point: the view direction is "
                       "undefined" % where)
    up = np.asarray(out["view_up"])
    if not np.linalg.norm(up) > 0:
        raise RafError("%s: camera view_up is the zero vector" % where)
    if not np.linalg.norm(np.cross(d / np.linalg.norm(d), up)) > 1e-9 * np.linalg.norm(up):
        raise RafError("%s: camera view_up is parallel to the view direction "
                       "(focal_point - position)" % where)
    out.update(view_angle=float(angle), parallel_projection=parallel,
               parallel_scale=float(scale))
    return out
