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
    simple.Show(f, view)
    view.ResetCamera()
    simple.Render(view)
    if shots:
        simple.SaveScreenshot(str(Path(shots) / "gui_raf_filter.png"), view, ImageResolution=[640, 480])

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
    print("RAF_GUI_WORKFLOW ok max_difference=%.2e size=%dx%d" % (diff, w, h), flush=True)


try:
    main()
except Exception:  # noqa: BLE001 - the test reads this line
    print("RAF_GUI_WORKFLOW FAILED: %s" % traceback.format_exc().replace("\n", " | "), flush=True)
