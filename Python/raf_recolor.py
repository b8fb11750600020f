"""Recolour a RAF store with ParaView's own colour maps, and optionally show it in a render view.

    pvpython Python/raf_recolor.py STORE --preset "Cool to Warm" [--opacity-scale S|S0,S1,...]
                                   [--opacity TF.json] [--method M] [--background R G B]
                                   [-o out.png] [--show [--screenshot view.png]]

The plain-Python ``python -m raf recolor`` knows a dozen colour maps, interpolated in RGB. This
script uses ParaView's: the preset is applied to a colour transfer function object
(``GetColorTransferFunction`` + ``ApplyPreset``, i.e. ``vtkSMTransferFunctionPresets``), rescaled
to the store's bin range, and the bin colours are what that object returns at the bin centres,
so they are exactly the colours ParaView would map those values to (in the preset's own colour
space: diverging, Lab, ...). ``--tf`` takes a preset file instead. The image is then the
reconstruction of :func:`raf.reconstruct`, with opacity modulation when asked.

``--show`` puts the image into a ParaView render view as a ``vtkImageData`` with RGB scalars
(colours used directly, not mapped), so a GUI or pvpython user sees it; ``--screenshot``
saves that view (offscreen under ``xvfb-run`` in a batch run), otherwise the view is opened
interactively. Errors print one line and exit with status 2; nothing is written then.
"""

import argparse
import difflib
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import raf  # noqa: E402
from raf import modulation  # noqa: E402
from raf.errors import RafError  # noqa: E402


def parse_args(argv):
    p = argparse.ArgumentParser(prog="raf_recolor.py", description=__doc__.split("\n\n")[0])
    p.add_argument("store", metavar="STORE", help="store or entry directory")
    c = p.add_mutually_exclusive_group(required=True)
    c.add_argument("--preset", metavar="NAME", help="ParaView colour-map preset name")
    c.add_argument("--tf", metavar="TF.json", help="ParaView preset file (imported as ParaView "
                                                   "does, points in data units)")
    c.add_argument("--list-presets", action="store_true", help="print ParaView's preset names")
    p.add_argument("--opacity-scale", metavar="S|S0,S1,...",
                   help="opacity factors: one for every bin or one per bin")
    p.add_argument("--opacity", metavar="TF.json",
                   help="new opacity function (preset 'Points'); factors derived from it")
    p.add_argument("--method", default="auto",
                   help="opacity modulation method: auto, %s" % ", ".join(modulation.METHODS))
    p.add_argument("--background", nargs=3, type=float, default=(0.0, 0.0, 0.0),
                   metavar=("R", "G", "B"))
    p.add_argument("--time-step", type=int)
    p.add_argument("--view", type=int)
    p.add_argument("-o", "--output", metavar="OUT.png", help="write the recoloured image")
    p.add_argument("--show", action="store_true", help="show the image in a render view")
    p.add_argument("--screenshot", metavar="VIEW.png",
                   help="with --show: save the render view instead of interacting")
    return p.parse_args(argv)


def presets():
    """ParaView's preset manager (``vtkSMTransferFunctionPresets``)."""
    from paraview import servermanager
    return servermanager.vtkSMTransferFunctionPresets.GetInstance()


def preset_names():
    mgr = presets()
    return [mgr.GetPresetName(i) for i in range(mgr.GetNumberOfPresets())]


def bin_colors(entry, preset=None, tf_file=None):
    """(N, 3) colours of ParaView's transfer function at the entry's bin centres."""
    from paraview import simple

    lut = simple.GetColorTransferFunction("raf_recolor_%d" % os.getpid())
    if preset is not None:
        if not presets().HasPreset(preset):
            close = difflib.get_close_matches(preset, preset_names(), n=5, cutoff=0.5)
            raise RafError("unknown ParaView preset %r%s (--list-presets prints them all)"
                           % (preset, "; did you mean: %s?" % ", ".join(close) if close else ""))
        if not lut.ApplyPreset(preset, True):
            raise RafError("ParaView preset %r could not be applied as a colour map" % preset)
        lut.RescaleTransferFunction(*entry.range)
    else:
        # Rescaled to the bin range as ParaView applies presets (docs/conventions.md item 10).
        tf = raf.load_transfer_function(tf_file).for_range(entry.range)
        if not tf.rgb_points:
            raise RafError("%s: the preset has no 'RGBPoints'" % tf_file)
        lut.ColorSpace = tf.color_space if tf.color_space in (
            "RGB", "HSV", "Lab", "Diverging", "Lab/CIEDE2000", "Step") else "RGB"
        lut.RGBPoints = [float(v) for p in tf.rgb_points for v in p]
        lut.Discretize = 0  # the function itself, as raf.reconstruct evaluates a preset file
    ctf = lut.GetClientSideObject()
    ctf.Build()
    out = np.empty((entry.bins, 3))
    for k, v in enumerate(entry.bin_centers):
        ctf.GetColor(float(v), out[k])
    return np.clip(out, 0.0, 1.0)


def image_data(rgb8):
    """A vtkImageData (W x H x 1) with uint8 RGB point scalars, VTK rows bottom to top."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    height, width, _ = rgb8.shape
    img = vtkImageData()
    img.SetDimensions(width, height, 1)
    arr = numpy_to_vtk(np.ascontiguousarray(rgb8[::-1]).reshape(-1, 3), deep=True)
    arr.SetName("rgb")
    img.GetPointData().SetScalars(arr)
    return img


def show(rgb8, screenshot=None):
    """Show an 8-bit RGB image in a render view: colours used as they are (MapScalars off)."""
    from paraview import simple

    height, width, _ = rgb8.shape
    src = simple.PVTrivialProducer(registrationName="RAF recolour")
    src.GetClientSideObject().SetOutput(image_data(rgb8))
    view = simple.CreateView("RenderView")
    view.ViewSize = [width, height]
    view.OrientationAxesVisibility = 0
    view.Background = [0.0, 0.0, 0.0]
    try:  # ParaView 5.10+: the background is a palette colour unless told otherwise
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    d = simple.Show(src, view)
    d.Representation = "Slice"
    simple.ColorBy(d, ("POINTS", "rgb"))
    d.MapScalars = 0
    d.Ambient, d.Diffuse, d.Specular = 1.0, 0.0, 0.0  # the colours as they are, unlit
    view.InteractionMode = "2D"
    simple.ResetCamera(view)
    cam = view.GetActiveCamera()
    cam.SetParallelScale(0.5 * (height - 1))
    simple.Render(view)
    if screenshot:
        simple.SaveScreenshot(screenshot, view, ImageResolution=[width, height])
    else:
        simple.Interact(view)
    # Release the view's OpenGL context before the interpreter tears down (under Xvfb a context
    # destroyed after the display's connection is gone makes pvpython exit with an X error).
    simple.Delete(view)
    simple.Delete(src)


def run(a):
    if a.list_presets:
        print("\n".join(preset_names()))
        return
    if a.opacity is not None and a.opacity_scale is not None:
        raise RafError("give --opacity-scale or --opacity, not both")
    if a.screenshot and not a.show:
        raise RafError("--screenshot needs --show")
    if not a.output and not a.show:
        raise RafError("nothing to do: give -o OUT.png and/or --show")
    r = raf.open(a.store)
    entry = r.entry(time_step=a.time_step, view=a.view) if isinstance(r, raf.Store) else r
    scale = a.opacity
    if a.opacity_scale is not None:
        try:
            values = [float(v) for v in a.opacity_scale.split(",")]
        except ValueError:
            raise RafError("--opacity-scale must be a number or a comma list of numbers, got %r"
                           % a.opacity_scale) from None
        scale = values[0] if len(values) == 1 else values
    colors = bin_colors(entry, preset=a.preset, tf_file=a.tf)
    image = raf.reconstruct(entry, colors, background=a.background, opacity_scale=scale,
                            method=a.method)
    rgb8 = raf.to_uint8(image, "reconstruction")
    if a.output:
        raf.write_png(a.output, rgb8)
    if a.show:
        show(rgb8, a.screenshot)
    print("raf_recolor: %s, %d bins, colours %s%s%s"
          % (entry.path, entry.bins, a.preset or a.tf,
             "" if scale is None else ", opacity %s (method %s)"
             % (a.opacity or a.opacity_scale,
                modulation.check_method(a.method, entry.channels)),
             ", wrote %s" % a.output if a.output else ""), flush=True)


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        run(a)
    except (RafError, OSError) as exc:
        print("raf_recolor: error: %s" % exc, file=sys.stderr, flush=True)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
