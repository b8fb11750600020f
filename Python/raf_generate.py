"""Generate a RAF store from a volume file, offline, with pvbatch.

    pvbatch Python/raf_generate.py INPUT [options] -o STORE
    mpiexec -np 2 pvbatch Python/raf_generate.py INPUT [options] -o STORE

INPUT is anything ParaView opens as a vtkImageData (.vti, .pvti, .mhd, ...), any other dataset
ParaView reads that the filter can resample to image data (unstructured, rectilinear and
structured grids, polydata point clouds, AMR and multiblock data: .vtu, .vtr, .vts, .vtp, their
parallel .pvtu/.pvtr/.pvts/.pvtp, .vtm, .vthb/.vth, legacy .vtk, Exodus, ...; resampled inside the
filter to ``--sampling-dimensions``), a VolVis ``.slc`` volume, a raw file (``.raw`` with
``--dims X Y Z --dtype ...``, x fastest, little-endian), or a ParaView state file (``.pvsm``: the volume its reader opened, the array the view colours it by,
and the view's camera unless ``--camera`` or ``--views`` says otherwise). Every option is checked
before the volume is read, and the store appears only when complete (``docs/format.md``):
a bad option or a failure leaves nothing behind. Errors go to stderr and exit with status 2.
"""

import argparse
import decimal
import json
import math
import os
import re
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import raf  # noqa: E402  (after the path is set)
from raf import options  # noqa: E402
from raf.errors import RafError  # noqa: E402

RAW_TYPES = {  # --dtype -> (ParaView ImageReader DataScalarType, bytes)
    "uint8": ("unsigned char", 1),
    "int8": ("char", 1),
    "int16": ("short", 2),
    "uint16": ("unsigned short", 2),
    "int32": ("int", 4),
    "uint32": ("unsigned int", 4),
    "float32": ("float", 4),
    "float64": ("double", 8),
}
MAX_BYTES = options.MAX_OUTPUT_BYTES  # the filter's default MaximumOutputBytes
#: Arrays that readers and filters add for their own bookkeeping (VTK's vtkGhostType,
#: vtkValidPointMask, vtkOriginal*Ids; the Exodus/IOSS readers' ids, object_id, Global*Id,
#: Pedigree*Id): never the default --array while the input has another.
BOOKKEEPING = re.compile(r"^(vtk[A-Z].*|ids|object_id|ObjectId|(Global|Pedigree)(Node|Element)Id)$")


#: A negative number as pvbatch passes it: its command line turns "-20" into "--20" (it takes any
#: "-word" for an old single-dash option), so "--range -20 -10" arrives as "--range --20 --10".
_MANGLED_NUMBER = re.compile(r"^--?((\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)$")


def restore_negative_numbers(argv):
    """Undo pvbatch's rewriting of negative numbers ("--20" -> "-20"; no option of this script
    starts with a digit, so "--" and a number can only be a mangled value), and write a negative
    number in exponent form ("-2e1", which argparse takes for an option) as the same number in
    plain decimals ("-20")."""
    out = []
    for item in argv:
        m = _MANGLED_NUMBER.match(item)
        if m is None or (not item.startswith("--") and not m.group(3)):
            out.append(item)
            continue
        number = "-" + m.group(1)
        out.append(format(decimal.Decimal(number), "f") if m.group(3) else number)
    return out


class OneLineParser(argparse.ArgumentParser):
    """argparse, with a usage error as one line and a hint instead of the whole usage text."""

    def error(self, message):
        sys.stderr.write("%s: error: %s (see %s --help)\n" % (self.prog, message, self.prog))
        sys.exit(2)


#: The options of the command line, grouped for --help: every one a key of the project's
#: options table (Python/raf/options.json, docs/options.md), which gives its flags, type,
#: choices, default and help.
OPTION_GROUPS = [
    (None, ["output", "overwrite", "append", "encoding", "encoding_param"]),
    ("raw input", ["dims", "dtype", "spacing", "origin"]),
    ("inputs that are not image data (resampled by the filter)", ["sampling_dimensions"]),
    ("what to bin", ["array", "component", "cell_to_point", "bins", "range"]),
    ("image and camera", ["size", "camera", "azimuth", "elevation", "zoom", "parallel", "views"]),
    ("sampling and transfer functions", ["opacity", "tf_range", "sample_distance",
                                         "unit_distance", "channels", "depth_layers",
                                         "ground_truth",
                                         "ground_truth_per_bin", "ground_truth_opacity_scale",
                                         "background"]),
    ("time and threads", ["time_step", "threads"]),
    ("MPI runs (mpiexec -np P pvbatch ...)", ["compositing"]),
    ("limits on work (docs/conventions.md; refused before rendering)",
     ["max_samples_per_ray", "max_store_size"]),
    ("MPI runs, continued", ["boundary_exchange"]),
]


def parse_args(argv):
    p = OneLineParser(
        prog="raf_generate.py",
        description="Compute ray attenuation functions of a volume into a RAF store.")
    p.add_argument("input", help="volume file: anything ParaView opens, .raw with --dims/--dtype, "
                                 "or a ParaView source: source:NAME[:PROPERTY=JSON...], e.g. "
                                 "source:Wavelet:WholeExtent=[-20,20,-20,20,-20,20]")
    for title, keys in OPTION_GROUPS:
        g = p if title is None else p.add_argument_group(title)
        for key in keys:
            options.add_argument(g, key)
    return p.parse_args(restore_negative_numbers(argv))


def check_table_keys(a):
    """Every option against the options table: type, range, allowed values (the one message
    of raf.options.check, naming the option); what is special about an option follows in
    check_options."""
    if isinstance(a.component, str) and re.fullmatch(r"[-+]?\d+", a.component.strip()):
        a.component = int(a.component)
    for key in options.GENERATE_KEYS:
        if options.KEYS[key]["type"] in ("key_value", "opacity", "path", "string"):
            continue  # files and texts: checked where they are read
        value = getattr(a, key)
        if value is not None:
            setattr(a, key, options.check(key, value, label=options.flags(key)[-1]))


def fail(message):
    raise RafError(message)


def read_pvcc(path):
    """A ParaView camera file (.pvcc, *Save Camera* of the view) as the conventions' camera."""
    import xml.etree.ElementTree as ET
    from raf.pvstate import camera_of
    from raf.pvsupport import check_camera
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        fail("--camera %s: cannot read a ParaView camera file: %s" % (path, exc))
    props = {}
    for prop in root.iter("Property"):
        values = [e.get("value") for e in prop.findall("Element")]
        try:
            props[prop.get("name")] = [float(v) for v in values]
        except (TypeError, ValueError):
            fail("--camera %s: property %s holds a value that is not a number"
                 % (path, prop.get("name")))
    cam = camera_of(props, "--camera %s" % path, missing="not a ParaView camera file")
    return check_camera(cam, "--camera %s" % path)


def check_options(a):
    """Everything that can be checked without the volume, so that nothing is read or written
    for a run that cannot succeed."""
    a.source = None
    parse_size(a.max_store_size)
    if a.input.startswith("source:") and (a.dims or a.dtype):
        fail("input %s is a ParaView source: --dims and --dtype describe raw files only"
             % a.input)
    if a.input.startswith("source:"):
        # A ParaView source instead of a file: source:Wavelet or source:Wavelet:WholeExtent=...
        parts = a.input.split(":")
        props = {}
        for item in parts[2:]:
            key, _, value = item.partition("=")
            try:
                props[key] = json.loads(value)
            except ValueError:
                props[key] = value
        a.source = (parts[1], props)
    elif not os.path.exists(a.input):
        fail("input %s does not exist" % a.input)
    check_table_keys(a)
    w, h = a.size
    a.channel_list = tuple(a.channels)
    # the whole ray's RAF, and with layers one interval RAF per layer besides
    copies = 1 if a.depth_layers == 1 else 1 + a.depth_layers
    per_pixel = 4 * (a.bins * (1 + len(a.channel_list)) + 1) * copies
    need = per_pixel * w * h
    if need > MAX_BYTES:
        fail("--size %d %d with %d bins and %d channel(s) would need %.1f GiB of output "
             "(%d bytes per pixel); the limit is %.0f GiB"
             % (w, h, a.bins, len(a.channel_list), need / 1024 ** 3, per_pixel, MAX_BYTES / 1024 ** 3))
    a.component_index = -1 if a.component == "magnitude" else a.component

    a.state = None
    if a.input.lower().endswith(".pvsm") and not a.source:
        # A ParaView state: its volume and the camera of the view showing it (raf/pvstate.py).
        from raf.pvstate import read_state
        a.state = a.input
        a.input, state_array, state_camera = read_state(a.state)
        if a.array is None:
            a.array = state_array
    if a.input.lower().endswith((".pvcc", ".py")) and not a.source:
        fail("input %s is a ParaView %s, not a volume: give the volume file itself (a .pvcc "
             "camera goes to --camera)" % (a.input, {".pvcc": "camera file",
                                                      ".py": "script"}[os.path.splitext(
                                                          a.input.lower())[1]]))
    a.cameras = None
    if a.state and not a.camera and a.views == 1:
        from raf.pvsupport import check_camera
        a.cameras = [check_camera(state_camera, "state file %s" % a.state)]
    elif a.camera and a.camera.lower().endswith(".pvcc"):
        a.cameras = [read_pvcc(a.camera)]
        if a.views != 1:
            fail("--views cannot be combined with --camera")
    elif a.camera:
        try:
            with open(a.camera, encoding="utf-8") as fh:
                doc = json.load(fh)
        except (OSError, ValueError) as exc:
            fail("--camera %s: cannot read a JSON camera: %s" % (a.camera, exc))
        docs = doc if isinstance(doc, list) else [doc]
        if not docs:
            fail("--camera %s: the list of cameras is empty" % a.camera)
        from raf.pvsupport import check_camera
        a.cameras = [check_camera(c, "--camera %s" % a.camera) for c in docs]
        if a.views != 1:
            fail("--views cannot be combined with --camera: list one camera per view in the JSON")

    a.opacity_tf = None
    if a.opacity:
        a.opacity_tf = raf.load_transfer_function(a.opacity)
        if not a.opacity_tf.opacity_nodes:
            fail("--opacity %s: the preset has no opacity 'Points'" % a.opacity)
    a.gt_scale = None
    if a.ground_truth_opacity_scale:
        if not a.ground_truth:
            fail("--ground-truth-opacity-scale needs --ground-truth TF.json")
        try:
            factors = [float(x) for x in a.ground_truth_opacity_scale.split(",")]
        except ValueError:
            fail("--ground-truth-opacity-scale must be numbers, got %r" % a.ground_truth_opacity_scale)
        if len(factors) == 1:
            factors = factors * a.bins
        if len(factors) != a.bins:
            fail("--ground-truth-opacity-scale has %d factors for %d bins: give 1 or %d"
                 % (len(factors), a.bins, a.bins))
        if not all(math.isfinite(x) and x >= 0 for x in factors):
            fail("--ground-truth-opacity-scale factors must be finite and >= 0")
        a.gt_scale = factors
    a.gt_tf = None
    if a.ground_truth:
        a.gt_tf = raf.load_transfer_function(a.ground_truth)
        if not a.gt_tf.rgb_points:
            fail("--ground-truth %s: the preset has no colour 'RGBPoints'" % a.ground_truth)

    if a.dims or a.dtype or a.input.lower().endswith(".raw"):
        if not (a.dims and a.dtype):
            fail("raw input %s needs --dims X Y Z and --dtype" % a.input)
        size = os.path.getsize(a.input)
        want = a.dims[0] * a.dims[1] * a.dims[2] * RAW_TYPES[a.dtype][1]
        if size != want:
            fail("raw input %s has %d bytes, but --dims %d %d %d of %s need %d bytes"
                 % (a.input, size, *a.dims, a.dtype, want))

    a.steps = None
    if a.time_step != "all":
        try:
            a.steps = sorted({int(s) for s in a.time_step.split(",")})
        except ValueError:
            fail("--time-step must be 'all' or a comma list of indices, got %r" % a.time_step)
        if a.steps[0] < 0:
            fail("--time-step indices must be >= 0")
    a.encoding_params = {}
    for item in a.encoding_param:
        key, sep, value = item.partition("=")
        if not sep or not key:
            fail("--encoding-param must be KEY=VALUE, got %r" % item)
        try:
            a.encoding_params[key] = json.loads(value)
        except ValueError:
            a.encoding_params[key] = value
    # The encoding and its parameters, checked on a one-pixel entry before any rendering.
    import numpy as np
    try:
        raf.EntryData(time_step=0, time=0.0, view=0, attenuation=np.zeros((1, 1, a.bins), np.float32),
                      transmittance=np.ones((1, 1), np.float32), meta={"range": [0.0, 1.0]},
                      encoding=a.encoding, encoding_params=a.encoding_params or None)
    except RafError as exc:
        fail("--encoding %s: %s" % (a.encoding, str(exc).split(": ", 1)[-1]))
    if a.append and a.overwrite:
        fail("--append and --overwrite exclude each other")
    if a.append:
        raf.open(a.output)  # must be a readable store
    elif os.path.exists(a.output) and not a.overwrite:
        fail("output %s exists (use --overwrite to replace a store, or --append)" % a.output)
    here, out = os.path.realpath(os.getcwd()), os.path.realpath(a.output)
    if not a.append and (here == out or here.startswith(out + os.sep)):
        fail("output %s is the current directory or holds it: a store is replaced by renaming, "
             "so run from outside it (e.g. -o ../%s)" % (a.output, os.path.basename(out)))
    parent = os.path.dirname(os.path.abspath(a.output))
    if not os.path.isdir(parent):
        fail("output %s: directory %s does not exist" % (a.output, parent))
    if not os.access(parent, os.W_OK):
        fail("output %s: directory %s is not writable" % (a.output, parent))


def parse_size(text):
    """Bytes of a size given as a number with an optional K, M, G or T (powers of 1024)."""
    t = str(text).strip().upper().rstrip("B").rstrip("I")
    scale = 1
    if t and t[-1] in "KMGT":
        scale, t = 1024 ** ("KMGT".index(t[-1]) + 1), t[:-1]
    try:
        value = float(t) * scale
    except ValueError:
        value = float("nan")
    if not (value > 0 and math.isfinite(value)):
        fail("--max-store-size: expected a size such as 500M, 20G or 1e9 (bytes), got %r" % text)
    return value


def size_text(n):
    for unit, scale in (("TiB", 1024 ** 4), ("GiB", 1024 ** 3), ("MiB", 1024 ** 2),
                        ("KiB", 1024)):
        if n >= scale:
            return "%.2f %s" % (n / scale, unit)
    return "%d bytes" % n


def estimated_store_bytes(a, entries):
    """(estimate, bound) of the store's payload bytes: float32 exactly (both the same); the
    compressed encodings bounded by their uncompressed samples, and for png-depth without
    channels a typical size besides (raf.encodings.sizes; estimate None where there is none)."""
    from raf.encodings import check_params, sizes

    w, h = a.size
    params = check_params(a.encoding, a.encoding_params, a.bins, "--encoding")
    typical, bound = sizes.entry_estimate(a.encoding, params, w, h, a.bins,
                                          len(a.channel_list), a.depth_layers)
    extra = sizes.ground_truth_bytes(w, h) if a.gt_tf else 0
    if a.encoding == "float32":
        return float(entries) * (bound + extra), float(entries) * (bound + extra)
    return (None if typical is None else float(entries) * (typical + extra),
            float(entries) * (bound + extra))


def check_store_size(a, entries):
    """Print the store's estimated size before rendering, and refuse a run whose store would
    exceed --max-store-size: by its typical size where the encoding has one (png-depth without
    channels), else by its upper bound."""
    limit = parse_size(a.max_store_size)
    typical, bound = estimated_store_bytes(a, entries)
    w, h = a.size
    if a.encoding == "float32":
        size = size_text(bound)
    elif typical is None:
        size = "at most " + size_text(bound)
    else:
        size = "about %s (at most %s)" % (size_text(typical), size_text(bound))
    if rank() == 0:
        print("raf_generate: %d entr%s of %dx%d pixels, %d bins, encoding %s: store of %s"
              % (entries, "y" if entries == 1 else "ies", w, h, a.bins, a.encoding, size),
              flush=True)
    need = bound if typical is None else typical
    if need > limit:
        fail("%d entr%s of %dx%d pixels with %d bins in %s would make a store of %s, more "
             "than --max-store-size %s allows" % (
                 entries, "y" if entries == 1 else "ies", w, h, a.bins, a.encoding,
                 size if a.encoding == "float32" or typical is not None
                 else "up to " + size_text(bound), a.max_store_size))


def open_input(a):
    """The reader proxy, its array's point data check, and the time steps to process."""
    from raf.pvsupport import captured_vtk_output

    with captured_vtk_output() as output:
        try:
            result = _open_input(a)
        except RafError as exc:
            if output.errors:
                fail("input %s: ParaView cannot read it: %s" % (a.input, output.errors[-1]))
            raise exc from None
    if output.errors:
        fail("input %s: ParaView cannot read it: %s" % (a.input, output.errors[-1]))
    return result


def open_slc(path):
    """A VolVis .slc volume, which VTK reads (vtkSLCReader) but ParaView offers no reader for:
    converted to a temporary .vti (removed at exit) that every process then reads."""
    import atexit
    import shutil
    import tempfile
    from paraview import simple
    from vtkmodules.vtkIOImage import vtkSLCReader
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

    slc = vtkSLCReader()
    if not slc.CanReadFile(path):
        fail("input %s is not an SLC volume (bad magic number or header)" % path)
    slc.SetFileName(path)
    slc.Update()
    image = slc.GetOutput()
    if slc.GetErrorCode() or image.GetNumberOfPoints() == 0:
        fail("input %s: the SLC volume cannot be read (truncated or corrupt)" % path)
    scalars = image.GetPointData().GetScalars()
    if scalars is not None and not scalars.GetName():
        scalars.SetName("slc")
    folder = tempfile.mkdtemp(prefix="raf_slc_")
    atexit.register(shutil.rmtree, folder, True)
    vti = os.path.join(folder, os.path.splitext(os.path.basename(path))[0] + ".vti")
    writer = vtkXMLImageDataWriter()
    writer.SetFileName(vti)
    writer.SetInputData(image)
    if not writer.Write():
        fail("input %s: cannot convert the SLC volume (writing %s failed)" % (path, vti))
    return simple.XMLImageDataReader(FileName=[vti])


def _open_input(a):
    from paraview import simple

    if a.dims:
        name = a.array or "values"
        reader = simple.ImageReader(FileNames=[a.input])
        reader.DataScalarType = RAW_TYPES[a.dtype][0]
        reader.DataByteOrder = "LittleEndian"
        reader.FileDimensionality = 3
        reader.NumberOfScalarComponents = 1
        reader.DataExtent = [0, a.dims[0] - 1, 0, a.dims[1] - 1, 0, a.dims[2] - 1]
        reader.DataSpacing = a.spacing
        reader.DataOrigin = a.origin
        reader.ScalarArrayName = name
        a.array = name
    elif a.source:
        name, props = a.source
        factory = getattr(simple, name, None)
        if factory is None or not callable(factory):
            fail("input %s: ParaView has no source named %r" % (a.input, name))
        try:
            reader = factory(**props)
        except (AttributeError, TypeError, ValueError, RuntimeError) as exc:
            fail("input %s: %s" % (a.input, exc))
    elif a.input.lower().endswith(".slc"):
        reader = open_slc(a.input)
    else:
        try:
            reader = simple.OpenDataFile(a.input)
        except RuntimeError:
            reader = None
        if reader is None:
            fail("input %s: ParaView has no reader for this file" % a.input)
    times = list(getattr(reader, "TimestepValues", None) or [])
    if isinstance(times, float):
        times = [times]
    if a.steps is None:
        steps = list(range(max(1, len(times))))
    else:
        steps = a.steps
        if times and steps[-1] >= len(times):
            fail("--time-step %d: input %s has %d time step(s)" % (steps[-1], a.input, len(times)))
        if not times and steps != [0]:
            fail("--time-step: input %s has no time series, only step 0" % a.input)
    first_time = times[steps[0]] if times else None
    if first_time is None:
        reader.UpdatePipeline()
    else:
        reader.UpdatePipeline(first_time)
    info = reader.GetDataInformation()
    a.kind = check_resamplable(a, info)
    source = reader
    point_arrays = list(reader.PointData.keys())
    cell_arrays = list(reader.CellData.keys())
    if a.cell_to_point:
        source = simple.CellDatatoPointData(Input=reader)
        source.UpdatePipeline() if first_time is None else source.UpdatePipeline(first_time)
        point_arrays = list(source.PointData.keys())
        cell_arrays = []
    # A resampled input's cell array is averaged to its points first, as --cell-to-point does
    # (ParaView's pipeline would convert it so anyway for a filter asking for point data);
    # image data is sampled from point data only, so there the conversion is asked for.
    resampled = a.kind != "image"
    usable = point_arrays + (cell_arrays if resampled else [])
    if a.array is None:
        if not usable:
            fail("input %s has no point%s arrays%s" % (
                a.input, " or cell" if resampled else "",
                " (cell arrays %s: pass --cell-to-point)" % ", ".join(cell_arrays)
                if cell_arrays else ""))
        # Not an array readers and filters add for their own bookkeeping, when there are others.
        fields = [n for n in usable if not BOOKKEEPING.match(n)]
        a.array = (fields or usable)[0]
    if a.array not in usable:
        if a.array in cell_arrays:
            fail("input %s: array %r is cell data; the RAF samples point data: pass "
                 "--cell-to-point to convert it" % (a.input, a.array))
        fail("input %s has no %s array %r (%s)"
             % (a.input, "point or cell" if resampled else "point", a.array,
                "; ".join("%s arrays: %s" % (what, ", ".join(names) or "none")
                          for what, names in (("point", point_arrays), ("cell", cell_arrays))
                          if what == "point" or resampled)))
    if a.array not in point_arrays:
        print("raf_generate: cell array %r of input %s is averaged to its points before "
              "resampling (--cell-to-point)" % (a.array, a.input), flush=True)
        source = simple.CellDatatoPointData(Input=reader)
        source.UpdatePipeline() if first_time is None else source.UpdatePipeline(first_time)
        a.cell_to_point = True
    a.array_info = source.PointData[a.array]
    ncomp = a.array_info.GetNumberOfComponents()
    if a.component_index >= ncomp:
        fail("--component %d: array %r has %d component(s)" % (a.component_index, a.array, ncomp))
    bounds = info.GetBounds()
    source_meta = {"input": a.input if a.source else os.path.abspath(a.input),
                   "bounds": list(bounds)}
    if a.kind == "image":
        extent = info.GetExtent()
        source_meta["dims"] = [extent[1] - extent[0] + 1, extent[3] - extent[2] + 1,
                               extent[5] - extent[4] + 1]
    else:
        # The dims of the image the RAF was computed on are known once the filter has
        # resampled (generate fills them in); here what was read.
        source_meta.update(data_type=info.GetDataClassName(), points=info.GetNumberOfPoints(),
                           cells=info.GetNumberOfCells())
    if a.dims:
        source_meta.update(origin=a.origin, spacing=a.spacing, dtype=a.dtype)
    return source, [(s, times[s] if times else 0.0, bool(times)) for s in steps], source_meta


def check_resamplable(a, info):
    """The kind of input (raf.pvsupport.input_kind): image data, or a dataset the filter
    resamples; anything else, or no points at all, is refused naming the file."""
    from raf.pvsupport import input_kind

    kind = input_kind(info.DataInformation)
    what = info.GetDataClassName()
    if kind is None:
        fail("input %s holds a %s, which the RAF cannot resample: it needs image data or a "
             "dataset (unstructured, rectilinear or structured grid, polydata points, AMR, "
             "multiblock)" % (a.input, what))
    if kind == "composite points":
        fail("input %s holds polydata inside a %s: point clouds are resampled only as one "
             "polydata (merge the blocks into one point set first)" % (a.input, what))
    if info.GetNumberOfPoints() == 0:
        fail("input %s holds a %s with no points" % (a.input, what))
    if kind == "image" and any(a.sampling_dimensions):
        print("raf_generate: note: input %s is image data, used as it is: --sampling-dimensions "
              "applies to inputs that are resampled" % a.input, file=sys.stderr, flush=True)
    return kind


def apply_tf_range(a, resampled_range=None):
    """Presets as ParaView applies them: stretched onto the bin range (``--range``, else the
    array's data range as ParaView reports it, or for a resampled input ``resampled_range``,
    the range of the resampled field that the filter bins) unless ``--tf-range preset``. The
    ground truth's colours become dense RGB points (its colour space sampled finely), so that
    the filter, the store's record of the colours and every reconstruction interpolate the same
    function."""
    if a.range is not None:
        rng = tuple(a.range)
    elif resampled_range is not None:
        rng = tuple(resampled_range)
    else:
        info = a.array_info
        comps = info.GetNumberOfComponents()
        lo, hi = info.GetRange(-1 if a.component_index < 0 and comps > 1 else
                               max(0, a.component_index))
        rng = (lo, hi) if hi > lo else (lo - 0.5, hi + 0.5)  # conventions item 1
    if a.opacity_tf is not None:
        a.opacity_tf = a.opacity_tf.for_range(rng, a.tf_range)
    if a.gt_tf is not None:
        gt = a.gt_tf.for_range(rng, a.tf_range)
        a.gt_tf = raf.TransferFunction(name=gt.name, color_space="RGB",
                                       rgb_points=raf.tf.dense_rgb_points(gt),
                                       opacity_points=gt.opacity_points,
                                       opacity_nodes=gt.opacity_nodes, path=gt.path,
                                       data_units=True)


class Progress:
    """One line per finished view on stderr: count, elapsed time and the estimated time left
    (plain lines, no terminal control, so logs and pipes read well)."""

    def __init__(self, total):
        self.total, self.done, self.start = total, 0, time.perf_counter()

    def step(self, what):
        self.done += 1
        elapsed = time.perf_counter() - self.start
        left = elapsed / self.done * (self.total - self.done)
        print("raf_generate: [%d/%d] %s done, %.1f s elapsed, about %.1f s left"
              % (self.done, self.total, what, elapsed, left), file=sys.stderr, flush=True)


def view_settings(a):
    """One FilterSettings per view."""
    from raf.pvsupport import FilterSettings
    base = dict(array=a.array, component=a.component_index, bins=a.bins, size=tuple(a.size),
                scalar_range=tuple(a.range) if a.range else None, zoom=a.zoom,
                elevation=a.elevation, parallel=a.parallel, sample_distance=a.sample_distance,
                unit_distance=a.unit_distance,
                opacity_nodes=a.opacity_tf.opacity_nodes if a.opacity_tf else None,
                channels=a.channel_list, threads=a.threads, compositing=a.compositing,
                boundary_exchange=a.boundary_exchange, max_samples_per_ray=a.max_samples_per_ray,
                depth_layers=a.depth_layers)
    if a.cameras:
        return [FilterSettings(camera=c, **base) for c in a.cameras]
    return [FilterSettings(azimuth=a.azimuth + 360.0 * v / a.views, **base) for v in range(a.views)]


def new_filter(source, a):
    """A RayAttenuation filter on ``source`` that resamples a non-image input to
    --sampling-dimensions (set once per filter: the settings of each view leave it alone)."""
    from raf import pvsupport
    f = pvsupport.new_filter(source)
    f.SamplingDimensions = [int(n) for n in a.sampling_dimensions]
    return f


def processes():
    """MPI processes of this pvbatch run (1 without MPI)."""
    from paraview import servermanager
    pm = servermanager.vtkProcessModule.GetProcessModule()
    return max(1, pm.GetNumberOfLocalPartitions())


def generate(a):
    from paraview import simple  # noqa: F401  (starts the ParaView session)
    from raf import outputfields, pvsupport

    check_not_symmetric()
    check_options(a)
    start = time.perf_counter()
    pvsupport.load_plugin()
    source, steps, source_meta = open_input(a)
    check_store_size(a, len(steps) * len(view_settings(a)))
    f = new_filter(source, a)
    resampled_range = None
    if a.kind != "image" and a.range is None and (a.opacity_tf or a.gt_tf):
        # Presets are stretched over the range of the field the filter bins: for a resampled
        # input that of the resampled field (zero where no cell holds an image point), known
        # after one resampling (a one-pixel RAF of the first step).
        first = view_settings(a)[0]
        pvsupport.configure(f, pvsupport.FilterSettings(**{**first.__dict__, "size": (1, 1),
                                                           "channels": (), "depth_layers": 1}))
        resampled_range = pvsupport.fetch_result(
            f, steps[0][1] if steps[0][2] else None)["meta"]["range"]
    apply_tf_range(a, resampled_range)
    settings = view_settings(a)
    progress = Progress(len(steps) * len(settings))

    g = None
    if a.gt_tf:
        g = new_filter(source, a)
        g.OutputMode = 1
        g.ColorFunction = pvsupport.color_proxy(a.gt_tf.rgb_points)
        g.PerBinColors = 1 if a.ground_truth_per_bin else 0

    writer = None if a.append else raf.StoreWriter(a.output, overwrite=a.overwrite)
    try:
        for step, t, timed in steps:
            for view, s in enumerate(settings):
                t0 = time.perf_counter()
                opacity = pvsupport.configure(f, s)
                result = pvsupport.fetch_result(f, t if timed else None)
                meta = result["meta"]
                entry_source = dict(source_meta)
                if a.kind != "image":
                    # The image the RAF was computed on: the filter's resampling of the input.
                    f.UpdatePropertyInformation()
                    entry_source["dims"] = [int(n) for n in
                                            f.GetPropertyValue("LastSamplingDimensions")]
                    if view == 0:
                        print("raf_generate: step %d: the %s is resampled to %d x %d x %d points"
                              % (step, source_meta["data_type"], *entry_source["dims"]),
                              flush=True)
                ground_truth = None
                if g is not None:
                    gs = pvsupport.FilterSettings(**{**s.__dict__, "channels": (),
                                                     "bin_opacity_scale": a.gt_scale,
                                                     "depth_layers": 1})
                    if a.gt_tf.opacity_nodes:
                        gs.opacity_nodes = a.gt_tf.opacity_nodes
                        pvsupport.configure(g, gs)
                    else:
                        pvsupport.configure(g, gs, opacity=opacity)
                    # The ground truth bins (per-bin colours) and samples as the RAF does.
                    g.UseCustomRange = 1
                    g.ScalarRange = meta["range"]
                    gres = pvsupport.fetch_result(g, t if timed else None)
                    ground_truth = {"rgb": gres["rgb"], "transmittance": gres["transmittance"],
                          "color": [list(p[:4]) for p in a.gt_tf.rgb_points],
                          "opacity": gres["meta"]["opacity"], "background": list(a.background)}
                    if a.gt_scale is not None:
                        ground_truth["opacity_scale"] = a.gt_scale
                entry = outputfields.entry_from_result(
                    result, time_step=step, time=t, view=view, array=a.array,
                    component_index=a.component_index, custom_range=bool(a.range),
                    source=entry_source, generator="raf_generate.py %s" % raf.__version__,
                    processes=processes(), generate_s=time.perf_counter() - t0,
                    encoding=a.encoding, encoding_params=a.encoding_params,
                    ground_truth=ground_truth)
                if writer is not None:
                    writer.add(**entry)
                else:
                    raf.append_entry(a.output, **entry)
                tm = entry["meta"]["timings"]
                print("raf_generate: step %d view %d: %dx%d, %d bins, %.3g samples in %.3f s on "
                      "%d thread(s) = %.3g samples/s/thread; filter %.3f s, entry %.3f s"
                      % (step, view, a.size[0], a.size[1], a.bins, tm["samples"], tm["sampling_s"],
                         tm["threads"], tm["samples_per_second_per_thread"], tm["total_s"],
                         tm["generate_s"]), flush=True)
                progress.step("step %d view %d" % (step, view))
        if writer is not None:
            writer.commit()
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    print("raf_generate: wrote %s (%d entr%s) in %.2f s"
          % (a.output, len(steps) * len(settings), "y" if len(steps) * len(settings) == 1 else "ies",
             time.perf_counter() - start), flush=True)


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        generate(a)
    except (RafError, OSError) as exc:
        if rank() == 0:
            print("raf_generate: error: %s" % exc, file=sys.stderr, flush=True)
        if symmetric():
            # Every process runs the script under --sym: the others wait until process 0 has
            # printed, or mpiexec, seeing one of them fail, may kill it before it does.
            from vtkmodules.vtkParallelCore import vtkMultiProcessController
            vtkMultiProcessController.GetGlobalController().Barrier()
        return 2
    return 0


def rank():
    """This process's MPI rank (0 without MPI)."""
    from vtkmodules.vtkParallelCore import vtkMultiProcessController
    c = vtkMultiProcessController.GetGlobalController()
    return c.GetLocalProcessId() if c is not None else 0


def symmetric():
    """Whether this is ``pvbatch --sym`` on more than one process."""
    from paraview import servermanager
    pm = servermanager.vtkProcessModule.GetProcessModule()
    return bool(pm.GetSymmetricMPIMode() and pm.GetNumberOfLocalPartitions() > 1)


def check_not_symmetric():
    """``pvbatch --sym`` runs this script on every process separately, each with its own
    client: each would render its own piece and publish it as the whole image. Refuse it."""
    if symmetric():
        fail("pvbatch --sym is not supported: run 'mpiexec -np N pvbatch raf_generate.py ...' "
             "without --sym (the processes then render one image together)")


if __name__ == "__main__":
    status = main()
    # Only a failure exits early: under MPI, pvbatch must end the script normally so that every
    # process finalizes together (an exit on rank 0 alone aborts the job).
    if status:
        sys.exit(status)
