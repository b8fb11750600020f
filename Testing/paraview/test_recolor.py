"""The RayAttenuationRecolor filter (issue 11, item 3) in pvpython, against raf.reconstruct.

Inputs: the RayAttenuation filter's output, and a store written by the Python package and
opened with the store reader (File > Open in the GUI). The recoloured image must equal
raf.reconstruct on the same RAF within 1/255, for colour maps, presets (rescaled or not),
per-bin opacity factors with every method, a new opacity function, and a background.
"""

import time
from types import SimpleNamespace

import numpy as np
import pytest

from paraview import servermanager as sm
from paraview import simple
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkCommonDataModel import vtkImageData

import raf
from raf import pvsupport

simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
NS = globals()
TOL = 1.0 / 255.0
BINS = 12


@pytest.fixture(scope="module")
def raf_filter():
    src = simple.Wavelet(WholeExtent=[-8, 8, -8, 8, -8, 8])
    f = NS["RayAttenuationFunction"](Input=src, Scalars=["POINTS", "RTData"], NumberOfBins=BINS,
                                      ImageSize=[40, 30], Azimuth=25, Elevation=15,
                                      ComputeDepthMoment=1, ComputeOpticalDepth=1,
                                      TransferFunctionMode="Preset", Preset="Cool to Warm")
    r = pvsupport.fetch_result(f)
    entry = SimpleNamespace(bins=BINS, range=r["meta"]["range"], attenuation=r["attenuation"],
                            transmittance=r["transmittance"], depth_moment=r["depth_moment"],
                            optical_depth=r["optical_depth"], meta=r["meta"],
                            channels=("depth_moment", "optical_depth"))
    return f, entry


def recolored(rc):
    """The recoloured image, row 0 at the top, and its 8-bit colours."""
    rc.UpdatePipeline()
    img = sm.Fetch(rc)
    w, h, _ = img.GetDimensions()
    pd = img.GetPointData()
    rgb = vtk_to_numpy(pd.GetArray("reconstruction")).reshape(h, w, 3)[::-1]
    colors = vtk_to_numpy(pd.GetArray("colors")).reshape(h, w, 3)[::-1]
    assert pd.GetScalars().GetName() == "colors"
    return rgb.astype(np.float64), colors


def test_preset_rescaled_to_the_bins_equals_reconstruct(raf_filter):
    f, entry = raf_filter
    rc = NS["RayAttenuationRecolor"](Input=f, TransferFunctionMode="Preset",
                                     Preset="Viridis (matplotlib)", Background=[1.0, 1.0, 0.9])
    rgb, colors = recolored(rc)
    want = raf.reconstruct(entry, "viridis", background=(1.0, 1.0, 0.9))
    assert np.abs(rgb - want).max() <= TOL
    assert np.abs(colors.astype(int) - np.round(np.clip(want, 0, 1) * 255)).max() <= 1


def test_colour_map_of_python_and_editing_it_recolours(raf_filter):
    f, entry = raf_filter
    lut = sm.rendering.PVLookupTable(ColorSpace="Lab", RGBPoints=[
        entry.range[0], 0.1, 0.1, 0.6, 150.0, 0.9, 0.8, 0.2, entry.range[1], 0.7, 0.0, 0.1])
    rc = NS["RayAttenuationRecolor"](Input=f, LookupTable=lut)
    assert rc.TransferFunctionMode == "Explicit"
    preset = raf.TransferFunction(name="lab", color_space="Lab", data_units=True,
                                  rgb_points=[tuple(lut.RGBPoints[i:i + 4]) for i in range(0, 12, 4)])
    rgb, _ = recolored(rc)
    assert np.abs(rgb - raf.reconstruct(entry, preset)).max() <= TOL
    lut.RGBPoints = [entry.range[0], 1, 1, 1, entry.range[1], 1, 0, 0]
    rgb2, _ = recolored(rc)
    white_red = raf.TransferFunction(name="wr", color_space="Lab", data_units=True,
                                     rgb_points=[(entry.range[0], 1, 1, 1),
                                                 (entry.range[1], 1, 0, 0)])
    assert np.abs(rgb2 - raf.reconstruct(entry, white_red)).max() <= TOL
    assert np.abs(rgb2 - rgb).max() > 0.05


@pytest.mark.parametrize("method", ["layers", "depth", "consistent"])
def test_opacity_factors_with_every_method(raf_filter, method):
    f, entry = raf_filter
    factors = np.linspace(0.2, 2.5, BINS)
    rc = NS["RayAttenuationRecolor"](Input=f, TransferFunctionMode="Preset", Preset="Inferno (matplotlib)",
                                     OpacityModulation="Per-bin factors",
                                     BinOpacityScales=list(factors), Method=method)
    rgb, _ = recolored(rc)
    want = raf.reconstruct(entry, "inferno", opacity_scale=factors, method=method)
    assert np.abs(rgb - want).max() <= TOL
    plain = raf.reconstruct(entry, "inferno")
    assert np.abs(want - plain).max() > 0.02, "the factors changed nothing"


@pytest.mark.parametrize("method", ["layered", "auto"])
def test_depth_layers_with_the_layered_method(method):
    """A RAF with depth layers (DepthLayers 3): method layered (and auto, which picks it, as
    raf.reconstruct does) equals raf.reconstruct with method layered on the same layers."""
    src = simple.Wavelet(WholeExtent=[-8, 8, -8, 8, -8, 8])
    f = NS["RayAttenuationFunction"](Input=src, Scalars=["POINTS", "RTData"], NumberOfBins=BINS,
                                      ImageSize=[40, 30], Azimuth=25, Elevation=15,
                                      ComputeDepthMoment=1, ComputeOpticalDepth=1, DepthLayers=3,
                                      TransferFunctionMode="Preset", Preset="Cool to Warm")
    r = pvsupport.fetch_result(f)
    assert len(r["layers"]) == 3
    layers = [SimpleNamespace(attenuation=l["attenuation"], transmittance=l["transmittance"],
                              depth_moment=l["depth_moment"], optical_depth=l["optical_depth"])
              for l in r["layers"]]
    entry = SimpleNamespace(bins=BINS, range=r["meta"]["range"], attenuation=r["attenuation"],
                            transmittance=r["transmittance"], depth_moment=r["depth_moment"],
                            optical_depth=r["optical_depth"], meta=r["meta"], layers=layers,
                            channels=("depth_moment", "optical_depth"))
    factors = np.linspace(2.5, 0.2, BINS)
    rc = NS["RayAttenuationRecolor"](Input=f, TransferFunctionMode="Preset",
                                     Preset="Inferno (matplotlib)",
                                     OpacityModulation="Per-bin factors",
                                     BinOpacityScales=list(factors), Method=method)
    rgb, _ = recolored(rc)
    want = raf.reconstruct(entry, "inferno", opacity_scale=factors, method="layered")
    assert np.abs(rgb - want).max() <= TOL
    single = raf.reconstruct(entry, "inferno", opacity_scale=factors, method="consistent")
    assert np.abs(want - single).max() > 1e-3, "the layers made no difference to the model"


def test_new_opacity_function(raf_filter):
    f, entry = raf_filter
    s0, s1 = entry.range
    pts = [s0, 0.0, 0.5, 0.0, 0.5 * (s0 + s1), 0.6, 0.5, 0.0, s1, 0.1, 0.5, 0.0]
    sof = sm.piecewise_functions.PiecewiseFunction(Points=pts)
    rc = NS["RayAttenuationRecolor"](Input=f, TransferFunctionMode="Preset", Preset="Inferno (matplotlib)",
                                     OpacityModulation="New opacity function", OpacityFunction=sof)
    rgb, _ = recolored(rc)
    new = raf.TransferFunction(name="new", color_space="RGB", data_units=True,
                               opacity_points=[(pts[i], pts[i + 1]) for i in range(0, 12, 4)])
    want = raf.reconstruct(entry, "inferno", opacity_scale=new)
    assert np.abs(rgb - want).max() <= TOL


def test_store_opened_with_the_reader(raf_filter, tmp_path):
    _, entry = raf_filter
    path = tmp_path / "w.raf"
    w = raf.StoreWriter(path)
    for view in (0, 1):
        w.add(time_step=0, time=0.0, view=view, attenuation=entry.attenuation,
              transmittance=entry.transmittance, depth_moment=entry.depth_moment,
              optical_depth=entry.optical_depth,
              meta={"range": entry.range, "opacity": entry.meta["opacity"]})
    w.commit()
    reader = simple.OpenDataFile(str(path / "raf.json"))
    reader.View = 1
    rc = NS["RayAttenuationRecolor"](Input=reader, TransferFunctionMode="Preset",
                                     Preset="Black-Body Radiation",
                                     OpacityModulation="Per-bin factors", BinOpacityScales=[0.5])
    rgb, _ = recolored(rc)
    e = raf.open(path).entries[1]
    lut = sm.rendering.PVLookupTable()
    lut.ApplyPreset("Black-Body Radiation", False)
    pts = np.reshape(lut.RGBPoints, (-1, 4))
    preset = raf.TransferFunction(name="bb", color_space="RGB", rgb_points=[tuple(p) for p in pts])
    assert np.abs(rgb - raf.reconstruct(e, preset, opacity_scale=0.5)).max() <= TOL


def test_recolouring_512_squared_16_bins_is_well_under_a_second():
    rng = np.random.default_rng(3)
    H, W, N = 512, 512, 16
    F = rng.random((H * W, N)).astype(np.float32)
    F *= (0.9 / F.sum(axis=1, keepdims=True)).astype(np.float32)
    img = vtkImageData()
    img.SetDimensions(W, H, 1)
    a = numpy_to_vtk(F, deep=True)
    a.SetName("attenuation")
    img.GetPointData().AddArray(a)
    t = numpy_to_vtk(np.full(H * W, 0.1, np.float32), deep=True)
    t.SetName("transmittance")
    img.GetPointData().AddArray(t)
    r = vtkDoubleArray()
    r.SetName("raf_range")
    r.SetNumberOfComponents(2)
    r.InsertNextTuple2(0.0, 1.0)
    img.GetFieldData().AddArray(r)
    src = simple.PVTrivialProducer()
    src.GetClientSideObject().SetOutput(img)
    rc = NS["RayAttenuationRecolor"](Input=src, TransferFunctionMode="Preset", Preset="Turbo")
    rc.UpdatePipeline()
    algo = rc.GetClientSideObject()
    times = []
    for preset in ("Viridis (matplotlib)", "Cool to Warm", "Jet"):
        rc.Preset = preset
        start = time.perf_counter()
        rc.UpdatePipeline()
        times.append(time.perf_counter() - start)
    out = algo.GetOutputDataObject(0)
    assert out.GetNumberOfPoints() == H * W
    print("recolour 512x512x16: %.3f s (best of 3)" % min(times))
    assert min(times) < 0.5
