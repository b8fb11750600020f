"""Configuration and execution of the RAF Catalyst pipeline (``raf_pipeline.py``).

The pipeline script is a ParaView "v2" Catalyst script; this module holds what it does, so that
the script stays short and the C++ adaptor (``Adaptor/``) can check a configuration before the
simulation's first step (:func:`check`).

Configuration (``docs/insitu.md`` lists every key): a JSON object, taken from

1. ``$RAF_CATALYST_CONFIG``: a path to a JSON file, or the JSON text itself (starting with ``{``);
2. otherwise ``raf_pipeline.json`` next to the script, if it exists;
3. otherwise the defaults;

then every ``$RAF_CATALYST_<KEY>`` (``RAF_CATALYST_BINS=32``, ``RAF_CATALYST_OUTPUT=run.raf``;
the value is read as JSON, and as a plain string when it is not JSON) replaces that key.
Unknown keys and bad values are errors (:class:`raf.RafError`) that name the key.
"""

import json
import math
import os
import shutil
import sys
import time

#: Every key, with its default: the in-situ keys of the project's options table
#: (Python/raf/options.json, docs/options.md), which the C++ adaptor
#: (Adaptor/src/rafInsituConfig.cxx) reads with the same rules and messages.
def _options():
    try:
        from raf import options
    except ImportError:  # the script's directory first: Python/ holds the raf package
        add_python_paths(os.path.dirname(os.path.abspath(__file__)))
        from raf import options
    return options


ENV_CONFIG = "RAF_CATALYST_CONFIG"
ENV_PREFIX = "RAF_CATALYST_"
DEFAULT_FILE = "raf_pipeline.json"


def _error(message):
    from raf.errors import RafError
    return RafError(message)


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def read_config(script_dir=None, environ=None):
    """The raw configuration object and a description of where it came from."""
    env = os.environ if environ is None else environ
    text, where = None, "defaults"
    spec = env.get(ENV_CONFIG, "").strip()
    if spec:
        if spec.startswith("{"):
            text, where = spec, "$%s" % ENV_CONFIG
        else:
            try:
                with open(spec, encoding="utf-8") as f:
                    text = f.read()
            except OSError as exc:
                raise _error("$%s=%s: cannot read the configuration file: %s"
                             % (ENV_CONFIG, spec, exc.strerror)) from None
            where = spec
    elif script_dir and os.path.isfile(os.path.join(script_dir, DEFAULT_FILE)):
        where = os.path.join(script_dir, DEFAULT_FILE)
        with open(where, encoding="utf-8") as f:
            text = f.read()
    doc = {}
    if text is not None:
        try:
            doc = json.loads(text)
        except ValueError as exc:
            raise _error("%s: not valid JSON: %s" % (where, exc)) from None
        if not isinstance(doc, dict):
            raise _error("%s: the configuration must be a JSON object, got %s"
                         % (where, type(doc).__name__))
    for name, value in env.items():
        if not name.startswith(ENV_PREFIX) or name == ENV_CONFIG:
            continue
        key = name[len(ENV_PREFIX):].lower()
        try:
            doc[key] = json.loads(value)
        except ValueError:
            doc[key] = value
        where += " + $%s" % name
    return doc, where


class Config:
    """A validated configuration (attributes named as the keys)."""

    def __init__(self, doc, where="configuration"):
        options = _options()
        known = options.INSITU_KEYS
        unknown = sorted(set(doc) - set(known))
        if unknown:
            raise _error("%s: unknown key(s) %s; known keys: %s"
                         % (where, ", ".join(map(repr, unknown)), ", ".join(sorted(known))))
        # Every key of the table: type, range, allowed values and default (one message naming
        # the key and where the configuration came from); what is special about a key, or
        # about keys together, follows.
        c = {key: options.check(key, doc.get(key), where) for key in known}
        self.where = where

        def bad(key, wanted):
            return _error("%s: %r must be %s, got %r" % (where, key, wanted, c[key]))

        comp = c["component"]
        self.component_index = -1 if comp == "magnitude" else comp
        size = c["size"]
        self.channel_list = tuple(c["channels"])
        # the whole ray's RAF, and with depth layers one interval RAF per layer besides
        per_pixel = (4 * (c["bins"] * (1 + len(self.channel_list)) + 1)
                     * (1 if c["depth_layers"] == 1 else 1 + c["depth_layers"]))
        if per_pixel * size[0] * size[1] > options.MAX_OUTPUT_BYTES:
            raise _error("%s: 'size' %d x %d with %d bins would need %.1f GiB of output; the "
                         "limit is %g GiB" % (where, size[0], size[1], c["bins"],
                                              per_pixel * size[0] * size[1] / 1024 ** 3,
                                              options.MAX_OUTPUT_BYTES / 1024 ** 3))
        cams = c["cameras"]
        self.camera_list = None
        if cams is not None:
            if isinstance(cams, dict):
                cams = [cams]
            if not isinstance(cams, list) or not cams:
                raise bad("cameras", options.wanted("cameras"))
            if c["views"] != 1:
                raise _error("%s: 'views' cannot be combined with 'cameras': list one camera "
                             "per view" % where)
            from raf.pvsupport import check_camera
            self.camera_list = [check_camera(cam, "%s: 'cameras'[%d]" % (where, i))
                                for i, cam in enumerate(cams)]
        self.opacity_nodes = None
        op = c["opacity"]
        if isinstance(op, str):
            import raf
            if not os.path.isfile(op):
                raise _error("%s: 'opacity': transfer function file %s does not exist"
                             % (where, op))
            tf = raf.load_transfer_function(op)
            if not tf.opacity_nodes:
                raise _error("%s: 'opacity': %s has no opacity 'Points'" % (where, op))
            self.opacity_nodes = [list(n) for n in tf.opacity_nodes]
        elif isinstance(op, list):
            nodes = []
            for i, p in enumerate(op):
                if (not isinstance(p, list) or len(p) != 2 or not all(_is_number(v) for v in p)
                        or not 0 <= p[1] <= 1):
                    raise _error("%s: 'opacity'[%d] must be [v, a] with 0 <= a <= 1, got %r"
                                 % (where, i, p))
                if nodes and p[0] < nodes[-1][0]:
                    raise _error("%s: 'opacity' points must be sorted by v" % where)
                nodes.append([float(p[0]), float(p[1]), 0.5, 0.0])
            if not nodes:
                raise bad("opacity", "a non-empty list of [v, a] points")
            self.opacity_nodes = nodes
        elif op is not None:
            raise bad("opacity", options.wanted("opacity"))
        from raf import encodings
        encodings.check_params(c["encoding"], c["encoding_params"], c["bins"],
                               "%s: 'encoding_params'" % where)
        for key, value in c.items():
            setattr(self, key, value)
        self.output = os.path.abspath(c["output"])
        parent = os.path.dirname(self.output)
        if not os.path.isdir(parent):
            raise _error("%s: 'output' %s: directory %s does not exist" % (where, c["output"], parent))
        if os.path.exists(self.output) and not os.path.isfile(os.path.join(self.output, "raf.json")):
            raise _error("%s: 'output' %s exists and is not a RAF store" % (where, self.output))

    def triggered(self, step):
        return step >= self.start and (step - self.start) % self.frequency == 0

    def view_settings(self, array):
        """One raf.pvsupport.FilterSettings per view."""
        from raf.pvsupport import FilterSettings
        base = dict(array=array, component=self.component_index, bins=self.bins,
                    size=tuple(self.size), scalar_range=tuple(self.range) if self.range else None,
                    zoom=self.zoom, elevation=self.elevation, parallel=self.parallel,
                    sample_distance=self.sample_distance, unit_distance=self.unit_distance,
                    opacity_nodes=self.opacity_nodes, channels=self.channel_list,
                    threads=self.threads, compositing=self.compositing,
                    boundary_exchange=self.boundary_exchange, depth_layers=self.depth_layers)
        if self.camera_list:
            return [FilterSettings(camera=cam, **base) for cam in self.camera_list]
        return [FilterSettings(azimuth=self.azimuth + 360.0 * v / self.views, **base)
                for v in range(self.views)]


def quiet_silent_logging():
    """On a process whose VTK log prints nothing (ParaView's satellites: verbosity cutoff
    OFF), make ParaView's Python logger drop its records instead of formatting each one and
    handing it to VTK to discard. ParaView maps the OFF cutoff to Python's DEBUG level, so
    there every ``paraview.log`` call of its Catalyst modules (several per CoProcess) was
    formatted and emitted for nothing: 0.4 ms per CoProcess on each satellite against 25 us on
    process 0, enough to make every other process wait for the satellites at the filter's
    collectives. Nothing that would have been shown is lost."""
    import logging
    import paraview
    from vtkmodules.vtkCommonCore import vtkLogger
    logger = getattr(paraview, "logger", None)
    if logger is not None and vtkLogger.GetCurrentVerbosityCutoff() == vtkLogger.VERBOSITY_OFF:
        logger.setLevel(logging.CRITICAL + 1)


def add_python_paths(script_dir):
    """Put the directory holding the ``raf`` package beside this script's folder on
    ``sys.path``: ``Python/`` in the source tree (the parent of ``Python/catalyst``), or
    ``<prefix>/share/raf/python`` in an installation (``share/raf/catalyst`` beside it). That
    copy comes first, so the script runs with the package of its own version."""
    parent = os.path.dirname(os.path.abspath(script_dir))
    for d in (parent, os.path.join(parent, "python")):
        if os.path.isfile(os.path.join(d, "raf", "__init__.py")):
            if d not in sys.path:
                sys.path.insert(0, d)
            return


#: The configuration the C adaptor handed over (:func:`adopt_config`), or None.
_ADOPTED = None


def adopt_config(text, where):
    """Take the C adaptor's configuration, handed over once as the JSON text of the effective
    configuration it validated (its ``$RAF_CATALYST_<KEY>`` variables already applied): the
    pipeline script then uses it (:func:`load_config`) instead of reading files or the
    environment. Returns the :class:`Config`."""
    global _ADOPTED
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise _error("%s: not valid JSON: %s" % (where, exc)) from None
    _ADOPTED = Config(doc, where)
    return _ADOPTED


def adopted():
    """Whether a C adaptor handed its configuration over (:func:`adopt_config`)."""
    return _ADOPTED is not None


#: The C adaptor's sink (:func:`set_adaptor_sink`), or None.
_SINK = None

#: What a pipeline script that does not hand its views to the C adaptor's sink is told.
OLD_SCRIPT_MESSAGE = (
    "the Catalyst script is not this version's raf_pipeline.py (an older or customised copy): "
    "under the C adaptor each view's filter must go to the adaptor's sink "
    "(raf_catalyst_support.Pipeline.execute_for_adaptor, called from catalyst_execute when "
    "adaptor_sink() is set); start from Python/catalyst/raf_pipeline.py of this version")


def set_adaptor_sink(sink):
    """The C adaptor's Catalyst module hands over, at initialize, the callable that takes each
    view's filter after its update, ``sink(view, algorithm)`` (it keeps a shallow copy of the
    output: this process's rows as compositing left them), and takes it back (None) at
    finalize. With a sink the adaptor gathers the rows to process 0 and writes the entries
    (:meth:`Pipeline.execute_for_adaptor`)."""
    global _SINK
    _SINK = sink


def adaptor_sink():
    """The C adaptor's sink, or None (ParaView's miniapps, other adaptors: the script writes)."""
    return _SINK


def load_config(script_dir=None, environ=None):
    """The configuration the C adaptor handed over, when it did (and no ``environ`` is
    given); else the one :func:`read_config` finds."""
    if _ADOPTED is not None and environ is None:
        return _ADOPTED
    doc, where = read_config(script_dir, environ)
    return Config(doc, where)


def check(script_dir=None, config_text=None, where="configuration"):
    """Everything that can fail before the first step: the configuration (``config_text``, the
    C adaptor's, adopted with :func:`adopt_config`; else :func:`load_config`'s), the ``raf``
    package and the plugin. Returns the :class:`Config`; raises :class:`raf.RafError` (or
    ImportError)."""
    add_python_paths(script_dir or os.path.dirname(os.path.abspath(__file__)))
    import raf  # noqa: F401
    from raf import pvsupport
    config = (adopt_config(config_text, where) if config_text is not None
              else load_config(script_dir))
    pvsupport.plugin_path()
    return config


def require_channel(name):
    """In situ, refuse a channel the simulation does not provide (instead of rendering an empty
    producer of that name)."""
    from paraview.catalyst import detail
    if not detail.IsInsitu():
        return
    if not detail.IsInsituInput(name):
        desc = detail._get_active_data_description()
        have = []
        if desc is not None:
            have = [desc.GetInputDescriptionName(i)
                    for i in range(desc.GetNumberOfInputDescriptions())]
        raise _error("the simulation provides no Catalyst channel %r (channels: %s); set "
                     "'channel' in the configuration" % (name, ", ".join(have) or "none"))


def _processes():
    from paraview import servermanager
    pm = servermanager.vtkProcessModule.GetProcessModule()
    return max(1, pm.GetNumberOfLocalPartitions()), pm.GetPartitionId()


def compose_errors(pairs):
    """One message from every process's (error, part) pair ("" = no error): an error every
    process gave alike stands alone; otherwise one line per distinct error, naming the
    processes that gave it and what they hold ("ranks 1 (extent [0..9, 0..9, 0..4]), 2 (...):
    error"), as the C adaptor words its agreed errors. "" when no process failed."""
    if all(e for e, _ in pairs) and len({e for e, _ in pairs}) == 1:
        return pairs[0][0]
    distinct = {}
    for rank, (error, part) in enumerate(pairs):
        if error:
            distinct.setdefault(error, []).append("%d%s" % (rank, " (%s)" % part if part else ""))
    return "\n".join("%s %s: %s" % ("rank" if len(who) == 1 else "ranks", ", ".join(who), error)
                     for error, who in distinct.items())


def _extent_text(e):
    return "[%d..%d, %d..%d, %d..%d]" % tuple(e)


def describe_piece(data):
    """What a process holds, for messages naming it: its extent, or its type and size."""
    if data is None:
        return "no data"
    if data.IsA("vtkImageData") or data.IsA("vtkRectilinearGrid") or data.IsA("vtkStructuredGrid"):
        if data.GetNumberOfPoints() == 0:
            return "no data"
        return "extent " + _extent_text(data.GetExtent())
    if data.IsA("vtkDataSet"):
        return "%s, %d points" % (data.GetClassName(), data.GetNumberOfPoints())
    return data.GetClassName()


class _ExecutiveErrors:
    """Keeps the pipeline's own failure reports ("Algorithm ... returned failure for request:
    vtkInformation ...", a dump of the request on every process) out of the output: the
    filter's message, agreed over the processes, says what went wrong, once."""

    def __init__(self, proxy):
        from vtkmodules.util.misc import calldata_type
        from vtkmodules.util.vtkConstants import VTK_STRING

        @calldata_type(VTK_STRING)
        def on_error(_obj, _event, message):
            pass

        self._callback = on_error
        self._observed = []
        algorithm = proxy.GetClientSideObject()
        while algorithm is not None:
            executive = algorithm.GetExecutive()
            self._observed.append((executive, executive.AddObserver("ErrorEvent", on_error)))
            upstream = algorithm.GetInputAlgorithm() if algorithm.GetNumberOfInputPorts() and \
                algorithm.GetNumberOfInputConnections(0) else None
            algorithm = upstream

    def close(self):
        for executive, tag in self._observed:
            executive.RemoveObserver(tag)


#: The filter's point arrays, as they may appear in its output.
_IMAGE_ARRAYS = ("attenuation", "depth_moment", "optical_depth", "rgb", "transmittance")


def image_arrays(layers=1):
    """The point arrays of the filter's output that are gathered: the RAF's, and with
    ``layers`` L > 1 depth layers (DepthLayers) each layer's ``layer_NN_<array>``."""
    names = list(_IMAGE_ARRAYS)
    for l in range(layers if layers > 1 else 0):
        names += ["layer_%02d_%s" % (l, n) for n in ("attenuation", "transmittance",
                                                    "depth_moment", "optical_depth")]
    return tuple(names)


def image_header(local, layers=1):
    """What :func:`gather_image` needs to know of a process's piece: its extent, whether it
    has rows, and per point array (VTK type, components; 0, 0 when absent)."""
    has = local is not None and local.GetNumberOfPoints() > 0
    pd = local.GetPointData() if has else None
    header = list(local.GetExtent()) if has else [0, -1, 0, -1, 0, -1]
    header.append(1 if has else 0)
    for name in image_arrays(layers):
        a = pd.GetArray(name) if pd is not None else None
        header += [a.GetDataType(), a.GetNumberOfComponents()] if a is not None else [0, 0]
    return [int(v) for v in header]


def gather_image(local, controller, comm=None, headers=None, layers=1):
    """The filter's output rows, distributed over the processes after its compositing, joined
    into one ``vtkImageData`` on process 0 (``None`` on the others) by one gather of the piece
    extents and one raw gather per point array: no data-object serialisation and none of
    ParaView's generic gather (ReductionFilter, Fetch), which cost more than the RAF itself.
    ``comm`` (mpi4py, the same processes) moves the arrays as numpy buffers when given (the
    VTK controller's GatherV of a data array was 10 to 50 times slower here); else the
    controller's own gathers. ``headers``: every process's :func:`image_header`, when the
    caller has gathered them already (one collective less). Collective. Returns ``False`` on every process when process 0 holds no rows (then its
    field data may be missing: the caller uses the generic gather)."""
    from vtkmodules.vtkCommonCore import vtkDataArray, vtkIntArray
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    import numpy as np
    size = controller.GetNumberOfProcesses() if controller is not None else 1
    rank = controller.GetLocalProcessId() if controller is not None else 0
    has = local is not None and local.GetNumberOfPoints() > 0
    pd = local.GetPointData() if has else None
    if size == 1:
        return local if has else False
    if headers is not None:
        table = np.asarray(headers, dtype=np.int64).reshape(size, -1)
    else:
        header = image_header(local, layers)
        send = vtkIntArray()
        for v in header:
            send.InsertNextValue(v)
        every = vtkIntArray()
        controller.AllGather(send, every)
        table = vtk_to_numpy(every).reshape(size, len(header))
    if not table[0, 6]:
        return False
    merged = None
    if rank == 0:
        lo = [min(int(table[r, 2 * a]) for r in range(size) if table[r, 6]) for a in range(3)]
        hi = [max(int(table[r, 2 * a + 1]) for r in range(size) if table[r, 6])
              for a in range(3)]
        nx, ny = hi[0] - lo[0] + 1, hi[1] - lo[1] + 1
        merged = vtkImageData()
        merged.SetExtent(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])
        merged.SetOrigin(local.GetOrigin())
        merged.SetSpacing(local.GetSpacing())
        merged.GetFieldData().ShallowCopy(local.GetFieldData())
    for i, name in enumerate(image_arrays(layers)):
        kinds = [(int(table[r, 7 + 2 * i]), int(table[r, 8 + 2 * i])) for r in range(size)
                 if table[r, 7 + 2 * i]]
        if not kinds:
            continue
        vtk_type, comps = kinds[0]
        a = pd.GetArray(name) if pd is not None else None
        if a is None:
            a = vtkDataArray.CreateDataArray(vtk_type)
            a.SetNumberOfComponents(comps)
        if comm is not None:
            mine = np.ascontiguousarray(vtk_to_numpy(a).reshape(-1)) if a.GetNumberOfTuples() \
                else np.empty(0, dtype=_numpy_type(vtk_type))
            counts = [int(table[r, 1] - table[r, 0] + 1) * int(table[r, 3] - table[r, 2] + 1)
                      * comps if table[r, 6] and table[r, 7 + 2 * i] else 0 for r in range(size)]
            values = np.empty(sum(counts), dtype=mine.dtype) if rank == 0 else None
            comm.Gatherv(mine, [values, counts] if rank == 0 else None, root=0)
        else:
            recv = vtkDataArray.CreateDataArray(vtk_type)
            controller.GatherV(a, recv, 0)
            values = vtk_to_numpy(recv).reshape(-1) if rank == 0 else None
        if rank != 0:
            continue
        out = np.zeros((ny, nx, comps), dtype=values.dtype)
        at = 0
        for r in range(size):
            if not table[r, 6] or not table[r, 7 + 2 * i]:
                continue
            e = table[r, :6]
            w, h = int(e[1] - e[0] + 1), int(e[3] - e[2] + 1)
            n = w * h * comps
            out[e[2] - lo[1]:e[3] - lo[1] + 1, e[0] - lo[0]:e[1] - lo[0] + 1] = \
                values[at:at + n].reshape(h, w, comps)
            at += n
        v = numpy_to_vtk(out.reshape(nx * ny, comps), deep=1, array_type=vtk_type)
        v.SetName(name)
        merged.GetPointData().AddArray(v)
    return merged


def _numpy_type(vtk_type):
    from vtkmodules.util.numpy_support import get_numpy_array_type
    return get_numpy_array_type(vtk_type)


def _dir_bytes(path):
    total = 0
    for root, _, files in os.walk(path):
        for f in files:
            try:
                total += os.path.getsize(os.path.join(root, f))
            except OSError:
                pass
    return total


class Pipeline:
    """The RayAttenuation filter on the simulation's channel, writing one store entry per view
    for every triggered step. Every process calls :meth:`execute` (the fetch is collective);
    process 0 writes."""

    def __init__(self, config):
        self.config = config
        self.producer = None
        self.filter = None
        self.opacity = None
        self.array = config.array
        self.size, self.rank = _processes()
        self.prepared_output = False
        self.entries = 0
        self._comm = None
        self._part = ""
        self._configured = None  # the FilterSettings the filter holds
        self._adaptor = None  # under the C adaptor: the views' settings and the kept observers

    def setup(self):
        """Create the producer and the filter (in situ: at import, when Catalyst registers
        the simulation's channels)."""
        from paraview import simple
        from raf import pvsupport
        pvsupport.load_plugin()
        # In situ, a source registered under the channel's name is the simulation's data.
        self.producer = simple.PVTrivialProducer(registrationName=self.config.channel)
        self.filter = pvsupport.new_filter(self.producer)
        # A simulation's blocks are what its decomposition makes: the filter takes them as the
        # producer holds them (any layout; nothing cropped), and resamples non-image data.
        self.filter.PiecesAsGiven = 1 if self.config.pieces_as_given else 0
        self.filter.SamplingDimensions = list(self.config.sampling_dimensions)
        if self.config.opacity_nodes is not None:
            self.opacity = pvsupport.opacity_proxy(self.config.opacity_nodes)

    def bind_v1(self, data_description):
        """v1 loader: hand the grid of the data description to the producer (the v2 loader's
        helper does this itself), with the whole extent of structured data."""
        channel = data_description.GetInputDescriptionByName(self.config.channel)
        if channel is None:
            have = [data_description.GetInputDescriptionName(i)
                    for i in range(data_description.GetNumberOfInputDescriptions())]
            raise _error("the simulation provides no Catalyst channel %r (channels: %s); set "
                         "'channel' in the configuration" % (self.config.channel,
                                                             ", ".join(have) or "none"))
        if self.filter is None:
            self.setup()
        grid = channel.GetGrid()
        tp = self.producer.GetClientSideObject()
        tp.SetOutput(grid, data_description.GetTime())
        if grid is not None and (grid.IsA("vtkImageData") or grid.IsA("vtkRectilinearGrid")
                                 or grid.IsA("vtkStructuredGrid")):
            tp.SetWholeExtent(list(channel.GetWholeExtent()))
        self.producer.MarkModified(self.producer)
        self.filter.MarkModified(self.filter)

    def _adaptor_array(self):
        """Under the C adaptor: the name of the one point array of its channel (the array it
        validated), taken as the array to bin; None when the channel holds no such array."""
        if self.array is not None:
            return self.array
        data = self.producer.GetClientSideObject().GetOutputDataObject(0)
        pd = data.GetPointData() if data is not None and data.IsA("vtkImageData") else None
        if pd is None or pd.GetNumberOfArrays() != 1 or not pd.GetArrayName(0):
            return None
        self.array = pd.GetArrayName(0)
        return self.array

    def _local_description(self, time_value):
        """This process's view of the channel, without raising: (array name or None, error
        message or "", source metadata). Every process must reach the filter's collective
        steps, so problems are agreed on first (:meth:`_agree`)."""
        from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
        from vtkmodules.util.numpy_support import get_numpy_array_type
        import numpy as np
        tp = self.producer.GetClientSideObject()
        tp.UpdateInformation()  # the whole extent; the data is the simulation's, as set
        data = tp.GetOutputDataObject(0)
        self._part = describe_piece(data)
        if data is None or not (data.IsA("vtkDataSet") or data.IsA("vtkCompositeDataSet")):
            return None, ("channel %r holds %s; the RAF needs image data or a dataset it can "
                          "resample" % (self.config.channel,
                                        data.GetClassName() if data is not None else "nothing")), None
        image = data if data.IsA("vtkImageData") else None
        # A representative dataset for the array names: the data itself, or its first leaf
        # with points. Non-image data is resampled, which turns cell arrays into point arrays.
        leaf = data
        if data.IsA("vtkCompositeDataSet"):
            leaf = None
            it = data.NewIterator()
            it.InitTraversal()
            while not it.IsDoneWithTraversal():
                d = it.GetCurrentDataObject()
                if d is not None and d.IsA("vtkDataSet") and d.GetNumberOfPoints() > 0:
                    leaf = d
                    break
                it.GoToNextItem()
        pd = leaf.GetPointData() if leaf is not None else None
        arrays = [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())] if pd else []
        arrays = [a for a in arrays if a not in ("vtkGhostType", "vtkValidPointMask")]
        by_name = {a: pd.GetArray(a) for a in arrays}
        if leaf is not None and image is None:
            cd = leaf.GetCellData()
            for i in range(cd.GetNumberOfArrays()):
                a = cd.GetArrayName(i)
                if a and a not in by_name and a != "vtkGhostType":
                    arrays.append(a)
                    by_name[a] = cd.GetArray(a)
        has_points = data.GetNumberOfPoints() > 0
        name = self.array
        if name is None and arrays:
            name = arrays[0]
        error = ""
        if has_points:
            if name is None:
                error = "channel %r has no point arrays" % self.config.channel
            elif name not in arrays and image is not None and leaf.GetCellData().GetArray(name):
                # Image data is sampled as it is (only other datasets are resampled, which
                # turns cell arrays into point arrays): a cell-centred field cannot be used.
                error = ("channel %r: array %r is cell data; the RAF samples point data (hand "
                         "the channel a point array)" % (self.config.channel, name))
            elif name not in arrays:
                error = ("channel %r has no point array %r (point arrays: %s)"
                         % (self.config.channel, name, ", ".join(arrays) or "none"))
            else:
                ncomp = by_name[name].GetNumberOfComponents()
                if self.config.component_index >= ncomp:
                    error = ("'component' %d: array %r has %d component(s)"
                             % (self.config.component_index, name, ncomp))
        source = None
        if not error and image is not None:
            # The whole extent the simulation announced, with this piece's origin and spacing.
            info = tp.GetOutputInformation(0)
            whole = list(info.Get(sddp.WHOLE_EXTENT()) if info.Has(sddp.WHOLE_EXTENT())
                         else image.GetExtent())
            origin, spacing = list(image.GetOrigin()), list(image.GetSpacing())
            dims = [whole[2 * a + 1] - whole[2 * a] + 1 for a in range(3)]
            bounds = []
            for a in range(3):
                bounds += [origin[a] + spacing[a] * whole[2 * a],
                           origin[a] + spacing[a] * whole[2 * a + 1]]
            source = {"input": "in situ channel '%s'" % self.config.channel, "dims": dims,
                      "bounds": bounds, "origin": origin, "spacing": spacing}
        elif not error:
            source = {"input": "in situ channel '%s' (%s)"
                      % (self.config.channel, data.GetClassName())}
        if source is not None and name in by_name:
            source["dtype"] = np.dtype(get_numpy_array_type(by_name[name].GetDataType())).name
        if not has_points:
            source = None  # a process without data describes nothing (:meth:`_agree`)
        return (name if has_points else (name if name in arrays else None)), error, source

    def _communicator(self):
        """mpi4py view of ParaView's global controller, or None (one process, or no mpi4py)."""
        if self.size <= 1:
            return None
        if self._comm is None:
            try:
                from mpi4py import MPI  # noqa: F401  (initialises mpi4py on the MPI in use)
                from vtkmodules.vtkParallelMPI4Py import vtkMPI4PyCommunicator
                from paraview import servermanager
                pm = servermanager.vtkProcessModule.GetProcessModule()
                self._comm = vtkMPI4PyCommunicator.ConvertToPython(
                    pm.GetGlobalController().GetCommunicator())
            except Exception:  # no mpi4py: the filter's own agreement is all there is
                self._comm = False
        return self._comm or None

    def _agree(self, name, error, source):
        """Every process learns every process's array choice, error and source description;
        all raise alike. Returns the source of the first process holding data (process 0,
        which writes the entries, may hold none)."""
        comm = self._communicator()
        mine = (name, error, self._part, source)
        quads = comm.allgather(mine) if comm is not None else [mine]
        message = compose_errors([(e, part) for _, e, part, _ in quads])
        if message:
            raise _error(message)
        names = [n for n, _, _, _ in quads if n is not None]
        if self.array is None and names:
            self.array = names[0]
        if self.array is None:
            raise _error("channel %r has no point arrays" % self.config.channel)
        return next((s for _, _, _, s in quads if s is not None), None)

    def _update(self, time_value):
        """Run the filter (collective) and agree on its outcome over the processes: all raise
        alike, with one line per distinct error naming the processes. Returns this process's
        output and every process's :func:`image_header` (None on one process)."""
        from raf import pvsupport
        errors = pvsupport.VtkErrors(self.filter)
        quiet = _ExecutiveErrors(self.filter)
        local_error = ""
        try:
            # The VTK filter itself, asked for this process's piece as ParaView's proxy update
            # asks (piece = rank of size, no ghost levels): the same execution without the
            # server-manager round trip (command stream, information properties) per step.
            # The properties are on the filter already: the proxy pushes each one when set.
            self.filter.GetClientSideObject().UpdateTimeStep(
                float(time_value), self.rank, self.size, 0)
            errors.check("RayAttenuation filter")
        except Exception as exc:
            local_error = str(exc)
        finally:
            errors.close()
            quiet.close()
        # Every process learns every process's outcome before the collective gather: all
        # raise alike, with one line per distinct error naming the processes (rank 0 prints).
        # The same collective carries what the gather needs to know of every piece.
        local = self.filter.GetClientSideObject().GetOutputDataObject(0)
        header = image_header(local, self.config.depth_layers) if not local_error else None
        comm = self._communicator()
        triples = comm.allgather((local_error, self._part, header)) if comm is not None else [
            (local_error, self._part, header)]
        message = compose_errors([(e, part) for e, part, _ in triples])
        if message:
            raise _error(message)
        headers = [h for _, _, h in triples] if comm is not None else None
        return local, headers

    def _update_and_gather(self, time_value):
        """Run the filter (collective) and bring its whole image to process 0: the rows each
        process holds after the filter's own compositing, gathered raw (:func:`gather_image`),
        or ParaView's generic gather when process 0 holds no rows. Process 0 gets the arrays
        and metadata of :func:`raf.pvsupport.fetch_result`, the others None."""
        from paraview import servermanager
        from raf import pvsupport
        local, headers = self._update(time_value)
        comm = self._communicator()
        controller = (servermanager.vtkProcessModule.GetProcessModule().GetGlobalController()
                      if self.size > 1 else None)
        image = gather_image(local, controller, comm, headers, self.config.depth_layers)
        if image is False:
            return pvsupport.fetch_result(self.filter, time_value)
        return pvsupport.image_result(image) if self.rank == 0 else None

    def _prepare_output(self):
        """Process 0: replace the store when asked to, once, before the first entry."""
        if self.prepared_output or self.rank != 0:
            return
        self.prepared_output = True
        out = self.config.output
        if self.config.overwrite and os.path.isfile(os.path.join(out, "raf.json")):
            shutil.rmtree(out)

    def execute_for_adaptor(self, time_value, sink):
        """Under the C adaptor: update the filter for each view and hand it to the adaptor's
        ``sink(view, algorithm)``, which keeps the output (this process's rows, as the filter's
        compositing left them; no pixel copied); after CoProcess the adaptor gathers the rows
        to process 0 with its own gather (never ParaView's) and its writer thread appends the
        entries. The adaptor made the channel from the block it validated and agreed on before
        the step (the array by name, its components, the layout) and agrees on this step's
        errors after it, and it measures the phases (the filter's field data): nothing else
        runs here per step. Raises on this process's error (the caller hands it over)."""
        if self.filter is None:
            self.setup()
        if self._adaptor is None:
            from raf import pvsupport
            if self._adaptor_array() is None:
                raise _error("channel %r has no point arrays" % self.config.channel)
            # Once for the run: the views' settings (one view: set once, then never pushed
            # again), the VTK filter object, its error observers. The adaptor gathered and
            # checked every rank's block before the step (its layout), so the filter skips its
            # own collective checks of the inputs (LayoutAgreed: a property no panel shows).
            self.filter.LayoutAgreed = 1
            self._adaptor = (self.config.view_settings(self.array),
                             self.filter.GetClientSideObject(), pvsupport.VtkErrors(self.filter),
                             _ExecutiveErrors(self.filter))
        settings, algorithm, errors, _ = self._adaptor
        for view, s in enumerate(settings):
            if s != self._configured:
                from raf import pvsupport
                pvsupport.configure(self.filter, s, opacity=self.opacity)
                self._configured = s
            # As ParaView's proxy update asks: this process's piece, no ghost levels.
            algorithm.UpdateTimeStep(float(time_value), self.rank, self.size, 0)
            errors.check("RayAttenuation filter")
            sink(view, algorithm)

    def execute(self, step, time_value, hand_over=None):
        """Compute and write the entries of one step (no C adaptor: ParaView's miniapps, other
        Catalyst adaptors). Returns per-process figures (seconds): exchange, sampling,
        compositing, gather, write, total, entry bytes, views. Under the C adaptor (its sink
        set) this is a pipeline script older than the adaptor, or a custom copy of one: refused
        with a message saying so (``hand_over``: what such copies passed), instead of a store
        written twice or an adaptor waiting for images that never come."""
        if hand_over is not None or _SINK is not None:
            raise _error(OLD_SCRIPT_MESSAGE)
        import raf
        from raf import outputfields, pvsupport
        c = self.config
        start = time.perf_counter()
        if self.filter is None:
            self.setup()
        name, error, source = self._local_description(time_value)
        source = self._agree(name, error, source)
        settings = c.view_settings(self.array)
        figures = dict(exchange=0.0, sampling=0.0, compositing=0.0, gather=0.0, write=0.0,
                       bytes=0, views=len(settings))
        for view, s in enumerate(settings):
            t0 = time.perf_counter()
            if s != self._configured:  # one view: the same settings every step, set once
                pvsupport.configure(self.filter, s, opacity=self.opacity)
                self._configured = s
            result = self._update_and_gather(time_value)
            t1 = time.perf_counter()
            # This process's own phase times (the fetched metadata holds process 0's).
            own = outputfields.read_output_fields(
                self.filter.GetClientSideObject().GetOutputDataObject(0).GetFieldData(),
                required=("raf_timings",))["raf_timings"]
            figures["exchange"] += own["exchange_s"]
            figures["sampling"] += own["sampling_s"]
            figures["compositing"] += own["compositing_s"]
            figures["gather"] += max(0.0, (t1 - t0) - own["total_s"])
            if self.rank != 0:
                continue
            self._prepare_output()
            entry = raf.append_entry(c.output, **outputfields.entry_from_result(
                result, time_step=step, time=time_value, view=view, array=self.array,
                component_index=c.component_index, custom_range=bool(c.range), source=source,
                generator="raf_pipeline.py %s" % raf.__version__, processes=self.size,
                generate_s=t1 - t0, encoding=c.encoding, encoding_params=c.encoding_params,
                insitu={"path": "catalyst", "time_step": int(step), "frequency": c.frequency}))
            figures["write"] += time.perf_counter() - t1
            figures["bytes"] += _dir_bytes(entry.path)
            self.entries += 1
        figures["total"] = time.perf_counter() - start
        return figures


def publish_figures(data_description, figures, error):
    """Hand the figures (and an error message) to a C++ adaptor through the data description's
    user data (field arrays ``raf_figures`` and ``raf_error``); nothing without user data.
    Returns whether an adaptor takes them (then it reports the error)."""
    if data_description is None:
        return False
    fd = data_description.GetUserData()
    if fd is None:
        return False
    from raf import outputfields
    outputfields.write_figures(fd, figures, error)
    return True
