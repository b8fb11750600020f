"""The explore loop in the real ParaView application (issue 11, item 6).

Run by CTest as ``xvfb-run -a paraview --script=gui_workflow.py --exit``: the script runs in the
GUI's own Python shell, on the GUI's session, pipeline browser and render view, as a user's
clicks would. It loads the plugin, opens the project's generated test volume (analytic blobs,
41^3 uint8), applies Ray Attenuation Function (default: the Color Map Editor's colour map of the
array), changes that colour map (the proxy the Color Map Editor edits), applies Ray Attenuation
Recolor, and compares the image ParaView fetched from it with raf.reconstruct on the RAF. It
also saves screenshots of the view (docs/gui.md) when RAF_GUI_SCREENSHOTS names a folder.
Prints one line "RAF_GUI_WORKFLOW ok ..." on success, "RAF_GUI_WORKFLOW FAILED: ..." otherwise.
"""
import os
import sys
import traceback
from pathlib import Path
from types import SimpleNamespace

# The GUI runs the script without __file__: CTest names the source tree.
SOURCE = Path(os.environ.get("RAF_SOURCE_DIR", os.getcwd()))
sys.path.insert(0, str(SOURCE / "Python"))
sys.path.insert(0, str(SOURCE / "Testing"))


def main():
    import numpy as np
    from paraview import servermanager as sm
    from paraview import simple
    from vtkmodules.util.numpy_support import vtk_to_numpy

    import raf
    import volumes
    from raf import pvsupport

    shots = os.environ.get("RAF_GUI_SCREENSHOTS")
    simple.LoadPlugin(os.environ.get("RAF_PLUGIN") or pvsupport.plugin_path(), ns=globals())
    path, _ = volumes.analytic("blobs41")
    reader = simple.ImageReader(registrationName="blobs41", FileNames=[str(path)])
    reader.DataScalarType = "unsigned char"
    reader.DataExtent = [0, 40, 0, 40, 0, 40]
    reader.ScalarArrayName = "density"
    view = simple.GetActiveViewOrCreate("RenderView")
    view.ViewSize = [640, 480]
    shown = simple.Show(reader, view)
    simple.ColorBy(shown, ("POINTS", "density"))
    shown.RescaleTransferFunctionToDataRange(True)
    simple.Render(view)

    f = globals()["RayAttenuationFunction"](Input=reader, Scalars=["POINTS", "density"],
                                             NumberOfBins=16, ImageSize=[160, 120],
                                             Azimuth=30, Elevation=20,
                                             ComputeDepthMoment=1, ComputeOpticalDepth=1)
    assert f.TransferFunctionMode == "Color Map Editor", f.TransferFunctionMode
    lut = simple.GetColorTransferFunction("density")
    sof = simple.GetOpacityTransferFunction("density")
    sof.Points = [0.0, 0.0, 0.5, 0.0, 80.0, 0.02, 0.5, 0.0, 255.0, 0.5, 0.5, 0.0]
    simple.Hide(reader, view)
    empty = screenshot(view)
    fshown = simple.Show(f, view)
    simple.Render(view)
    # Visible where the volume was, in the camera the user had (no Reset Camera).
    seen = screenshot(view)
    changed = float((np.abs(seen - empty).sum(axis=2) > 0.05).mean())
    assert changed > 0.05, "the RAF output is not in view (%.3f of the pixels changed)" % changed
    # The raf_* helper arrays are not in the colour-by list.
    listed = colour_by_list(fshown)
    assert "transmittance" in listed and not [a for a in listed if a.startswith("raf_")], listed
    if shots:
        simple.SaveScreenshot(str(Path(shots) / "gui_raf_filter.png"), view, ImageResolution=[640, 480])

    # Switching to Ground-truth DVR keeps a colour array the output has (no "Failed to locate
    # selected scalars") and raises no error or warning.
    with counted_messages() as messages:
        f.OutputMode = "Ground-truth DVR"
        f.UpdatePipeline()
        simple.Render(view)
        colour = fshown.ColorArrayName[1]
        assert colour in f.PointData.keys(), "colour array %r gone in DVR mode" % colour
        f.OutputMode = "Ray attenuation function"
        f.UpdatePipeline()
        simple.Render(view)
    assert messages == [], "switching the output mode printed %s" % messages

    # The Color Map Editor edits this proxy: a preset chosen there.
    lut.ApplyPreset("Blue Orange (divergent)", True)
    rc = globals()["RayAttenuationRecolor"](Input=f, Background=[1.0, 1.0, 1.0])
    assert rc.TransferFunctionMode == "Color Map Editor"
    simple.Hide(f, view)
    rshown = simple.Show(rc, view)
    assert rshown.MapScalars == 0, "the recoloured image is mapped through a colour map"
    view.ResetCamera()
    simple.Render(view)
    if shots:
        simple.SaveScreenshot(str(Path(shots) / "gui_recolor.png"), view, ImageResolution=[640, 480])

    # The fetched image against raf.reconstruct on the RAF itself.
    r = pvsupport.fetch_result(f)
    entry = SimpleNamespace(bins=16, range=r["meta"]["range"], attenuation=r["attenuation"],
                            transmittance=r["transmittance"], meta=r["meta"],
                            depth_moment=r["depth_moment"], optical_depth=r["optical_depth"],
                            channels=("depth_moment", "optical_depth"))
    img = sm.Fetch(rc)
    w, h, _ = img.GetDimensions()
    got = vtk_to_numpy(img.GetPointData().GetArray("reconstruction")).reshape(h, w, 3)[::-1]
    from vtkmodules.vtkRenderingCore import vtkColorTransferFunction
    plain = vtkColorTransferFunction()
    plain.DeepCopy(lut.GetClientSideObject())
    rgb = [0.0, 0.0, 0.0]
    colours = []
    for c in raf.bin_centers(16, entry.range):
        plain.GetColor(float(c), rgb)
        colours.append(list(rgb))
    want = raf.reconstruct(entry, np.array(colours), background=(1, 1, 1))
    diff = float(np.abs(got - want).max())
    assert diff <= 1 / 255, "recolour differs from raf.reconstruct by %g" % diff

    # Editing the colour map again recolours (the recolour filter follows it).
    lut.ApplyPreset("Viridis (matplotlib)", True)
    simple.Render(view)
    img2 = sm.Fetch(rc)
    got2 = vtk_to_numpy(img2.GetPointData().GetArray("reconstruction")).reshape(h, w, 3)[::-1]
    assert np.abs(got2 - got).max() > 0.05, "editing the colour map did not recolour"
    if shots:
        simple.SaveScreenshot(str(Path(shots) / "gui_recolor_viridis.png"), view,
                              ImageResolution=[640, 480])

    # File > Open of a store, then RAF Recolor on it: the GUI's workflow without the volume.
    import tempfile
    folder = Path(tempfile.mkdtemp(prefix="raf_gui_"))
    store = folder / "blobs41.raf"
    simple.SaveData(str(store), proxy=f)
    for p in list(simple.GetSources().values()):
        simple.Hide(p, view)
    opened = simple.OpenDataFile(str(store / "raf.json"))
    names = [name for (name, _), p in simple.GetSources().items() if p is opened]
    assert names == ["blobs41.raf"], "the store is named %s in the pipeline browser" % names
    oshown = simple.Show(opened, view)
    simple.Render(view)
    listed = colour_by_list(oshown)
    assert not [a for a in listed if a.startswith("raf_")], listed
    if shots:
        simple.SaveScreenshot(str(Path(shots) / "gui_store_opened.png"), view,
                              ImageResolution=[640, 480])
    lut.ApplyPreset("Inferno (matplotlib)", True)
    src = globals()["RayAttenuationRecolor"](Input=opened, ColorMapArrayName="density",
                                             Background=[1.0, 1.0, 1.0])
    simple.Hide(opened, view)
    simple.Show(src, view)
    simple.Render(view)
    if shots:
        simple.SaveScreenshot(str(Path(shots) / "gui_store_recolor.png"), view,
                              ImageResolution=[640, 480])
    img3 = sm.Fetch(src)
    got3 = vtk_to_numpy(img3.GetPointData().GetArray("reconstruction")).reshape(h, w, 3)[::-1]
    entry3 = raf.open(str(store)).entry()
    plain.DeepCopy(lut.GetClientSideObject())
    colours = []
    for c in raf.bin_centers(16, entry3.range):
        plain.GetColor(float(c), rgb)
        colours.append(list(rgb))
    want3 = raf.reconstruct(entry3, np.array(colours), background=(1, 1, 1))
    diff3 = float(np.abs(got3 - want3).max())
    assert diff3 <= 1 / 255, "store recolour differs from raf.reconstruct by %g" % diff3

    # A non-image input in the GUI: the tetrahedra of the volume, resampled inside the filter
    # at the volume's own points, give the RAF of the volume itself.
    tets = simple.Tetrahedralize(Input=reader)
    u = globals()["RayAttenuationFunction"](Input=tets, Scalars=["POINTS", "density"],
                                             NumberOfBins=16, ImageSize=[160, 120],
                                             Azimuth=30, Elevation=20,
                                             SamplingDimensions=[41, 41, 41])
    simple.Show(u, view)
    simple.Render(view)
    ru = pvsupport.fetch_result(u)
    du = float(np.abs(ru["attenuation"] - r["attenuation"]).max())
    assert du < 1e-4, "the tetrahedra's RAF differs from the volume's by %g" % du
    print("RAF_GUI_WORKFLOW ok max_difference=%.2e store=%.2e unstructured=%.2e size=%dx%d"
          % (diff, diff3, du, w, h), flush=True)


def screenshot(view):
    """The view as float RGB in 0..1 (a screenshot through a temporary PNG)."""
    import tempfile
    import numpy as np
    from paraview import simple
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "view.png")
        simple.SaveScreenshot(path, view, ImageResolution=[320, 240])
        png = vtkPNGReader()
        png.SetFileName(path)
        png.Update()
        img = png.GetOutput()
        w, h, _ = img.GetDimensions()
        a = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[..., :3]
        return a.astype(np.float64) / 255.0


def colour_by_list(representation):
    """The arrays the toolbar's colour-by list offers for a representation."""
    prop = representation.GetProperty("ColorArrayName").SMProperty
    it = prop.NewDomainIterator()
    it.Begin()
    while not it.IsAtEnd():
        domain = it.GetDomain()
        if domain.IsA("vtkSMArrayListDomain"):
            return [domain.GetString(i) for i in range(domain.GetNumberOfStrings())]
        it.Next()
    raise AssertionError("the representation has no array list domain")


class counted_messages:
    """Errors and warnings VTK prints (to the GUI's Output Messages) inside the block."""

    def __enter__(self):
        from vtkmodules.vtkCommonCore import vtkOutputWindow
        self.window = vtkOutputWindow.GetInstance()
        self.messages = []
        self.tags = [self.window.AddObserver(e, lambda o, ev: self.messages.append(ev))
                     for e in ("ErrorEvent", "WarningEvent")]
        return self.messages

    def __exit__(self, *exc):
        for t in self.tags:
            self.window.RemoveObserver(t)
        return False


try:
    main()
except Exception:  # noqa: BLE001 - the test reads this line
    print("RAF_GUI_WORKFLOW FAILED: %s" % traceback.format_exc().replace("\n", " | "), flush=True)
