# script-version: 2
"""RAF Catalyst pipeline: a ray attenuation function store entry per triggered time step.

A ParaView Catalyst script for every legacy loader: ``vtkCPPythonScriptV2Pipeline`` (and
``vtkCPPythonPipeline::CreateAndInitializePipeline``, which picks it from the first line) calls
``catalyst_execute``; ``vtkCPPythonScriptPipeline`` (the v1 protocol of ParaView's older
examples and adaptors) calls the module-level ``RequestDataDescription(datadescription)`` and
``DoCoProcessing(datadescription)``. Either way it loads the RAF plugin, applies the
RayAttenuation filter to the channel the simulation provides (registration name ``input``
unless the configuration says otherwise: image data in any decomposition, or any dataset the
filter resamples to image data), and on every triggered step appends one entry per view to a
RAF store (process 0 writes with ``raf.append_entry``, atomically: the store is valid after
every step). Every process takes part in the filter's compositing and in the gather.

Configuration: a JSON file (``$RAF_CATALYST_CONFIG``, or ``raf_pipeline.json`` next to this
script) and ``$RAF_CATALYST_<KEY>`` variables; see ``docs/insitu.md``. For example::

    RAF_CATALYST_OUTPUT=wavelet.raf RAF_CATALYST_FREQUENCY=2 \\
    mpiexec -np 4 pvbatch --sym -m paraview.demos.wavelet_miniapp -t 6 --size 33 \\
        -s Python/catalyst/raf_pipeline.py --script-version 2
"""

import os
import sys


def _script_dir():
    """This script's folder, wherever the simulation runs from: under the v1 loader
    ``__file__`` is the path the adaptor gave (often relative to a directory the simulation
    has left), so the folders on ``sys.path`` (where that loader put it) are searched too."""
    candidates = []
    try:
        candidates.append(os.path.dirname(os.path.abspath(__file__)))
    except NameError:
        pass
    candidates += [os.path.abspath(p or os.curdir) for p in sys.path]
    for d in candidates:
        if os.path.isfile(os.path.join(d, "raf_catalyst_support.py")):
            return d
    return candidates[0] if candidates else os.getcwd()


_HERE = _script_dir()
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

import raf_catalyst_support as _support  # noqa: E402

_support.add_python_paths(_HERE)

from paraview.catalyst import detail as _detail  # noqa: E402

_support.quiet_silent_logging()

# The v2 loader imports the script with its helper active; the v1 loader does not.
_V2 = _detail.IsInsitu()

# Everything checked before the first step: a bad configuration stops the import, and
# Catalyst reports it, instead of failing at step 1000.
try:
    config = _support.load_config(_HERE)
except Exception as exc:
    from paraview import print_error
    print_error("raf_pipeline: the configuration has errors, nothing will be rendered: %s" % exc)
    raise

_pipeline = _support.Pipeline(config)
if _V2:
    from paraview import catalyst  # noqa: E402

    # Catalyst options: the global trigger skips the steps the configuration does not ask for,
    # before any data is requested from the simulation.
    options = catalyst.Options()
    options.GlobalTrigger = "TimeStep"
    options.GlobalTrigger.Frequency = config.frequency
    if config.start > 0:
        options.GlobalTrigger.UseStartTimeStep = 1
        options.GlobalTrigger.StartTimeStep = config.start
    # The pipeline on the simulation's channel, created at import, when Catalyst knows them.
    _support.require_channel(config.channel)
    _pipeline.setup()


def _report_error(step, error, description):
    """Hand an error (agreed: the same on every process, one line per distinct error naming
    the processes) to the C adaptor, which reports it, or else print it once, from process 0."""
    if _support.publish_figures(description, {}, error):
        return
    if _pipeline.rank == 0:
        for line in error.splitlines():
            print("raf_pipeline: error: step %d: %s" % (step, line), file=sys.stderr, flush=True)


def _run(step, time_value, description):
    # Under the C adaptor (which handed its configuration and a sink over) each view's image
    # goes to it, and it writes the entries; otherwise this script writes them.
    sink = _support.adaptor_sink()
    if sink is not None and description is not None and description.GetUserData() is not None:
        try:
            _pipeline.execute_for_adaptor(time_value, sink)
        except Exception as exc:  # the adaptor agrees on it and reports it
            _report_error(step, str(exc), description)
        return
    try:
        figures = _pipeline.execute(step, time_value)
    except Exception as exc:  # a bad step must not stop the simulation
        _report_error(step, str(exc), description)
        return
    _support.publish_figures(description, figures, "")
    if _pipeline.rank == 0:
        from paraview import print_info
        print_info("raf_pipeline: step %d: %d entr%s in %.3f s -> %s"
                   % (step, figures["views"], "y" if figures["views"] == 1 else "ies",
                      figures["total"], config.output))


def catalyst_execute(info):
    """v2 protocol."""
    step, time_value = int(info.timestep), float(info.time)
    description = getattr(info, "dataDescription", None)
    if not config.triggered(step):
        _support.publish_figures(description, {}, "")
        return
    _run(step, time_value, description)


def RequestDataDescription(datadescription):
    """v1 protocol: ask for the channel's mesh and fields on the steps that render."""
    if not config.triggered(int(datadescription.GetTimeStep())):
        return
    channel = datadescription.GetInputDescriptionByName(config.channel)
    if channel is not None:
        channel.AllFieldsOn()
        channel.GenerateMeshOn()


def DoCoProcessing(datadescription):
    """v1 protocol: render the triggered step from the grid the adaptor handed over."""
    step, time_value = int(datadescription.GetTimeStep()), float(datadescription.GetTime())
    if not config.triggered(step):
        _support.publish_figures(datadescription, {}, "")
        return
    try:
        _pipeline.bind_v1(datadescription)
    except Exception as exc:
        _report_error(step, str(exc), datadescription)
        return
    _run(step, time_value, datadescription)
