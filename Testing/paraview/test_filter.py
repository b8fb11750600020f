"""The plugin's RayAttenuation filter in pvpython, against independent truth.

Run inside pvpython (``Testing/paraview/run_pytest.py``): the plugin loads as a user loads it,
and its output is compared with the shared test vectors (an independent numpy implementation
of the conventions), with vtkCamera's own reset/azimuth/elevation/dolly, with magnitudes
computed by numpy, and with its own DVR mode.
"""

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from paraview import servermanager as sm
from paraview import simple
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkRenderingCore import vtkCamera, vtkRenderer

import raf
from raf import pvsupport

VECTORS = Path(__file__).resolve().parents[1] / "data" / "test-vectors"  # copied into the project
CASES = ["persp_8bins", "parallel_5bins_narrow_range", "persp_inside_16bins_channels"]

# As a user does it: LoadPlugin(path, ns=globals()) defines the filter's function here.
simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
NS = globals()


def test_plugin_defines_the_filter():
    assert "RayAttenuationFunction" in NS
    f = NS["RayAttenuationFunction"](Input=simple.Wavelet())
    assert f.GetXMLName() == "RayAttenuation"
    assert f.GetXMLLabel() == "Ray Attenuation Function"
    for prop in ("Scalars", "NumberOfBins", "ScalarRange", "ImageSize", "Position", "FocalPoint",
                 "ViewUp", "ViewAngle", "ParallelProjection", "ParallelScale", "OpacityFunction",
                 "SampleDistance", "OpacityUnitDistance"):
        assert prop in f.ListProperties(), prop


def trivial_producer(values, origin, spacing, name="f", cell=False):
    """A source proxy holding ``values`` (z, y, x[, c]) as a point (or cell) array."""
    img = vtkImageData()
    nz, ny, nx = values.shape[:3]
    if cell:
        img.SetDimensions(nx + 1, ny + 1, nz + 1)
    else:
        img.SetDimensions(nx, ny, nz)
    img.SetOrigin(*origin)
    img.SetSpacing(*spacing)
    comps = values.shape[3] if values.ndim == 4 else 1
    arr = numpy_to_vtk(values.reshape(-1, comps) if comps > 1 else values.ravel(), deep=True)
    arr.SetName(name)
    (img.GetCellData() if cell else img.GetPointData()).AddArray(arr)
    src = simple.PVTrivialProducer()
    src.GetClientSideObject().SetOutput(img)
    src.UpdatePipeline()
    return src


def vector_case(name):
    c = json.loads((VECTORS / (name + ".json")).read_text())
    vol = c["volume"]
    nx, ny, nz = vol["dims"]
    values = np.fromfile(VECTORS / vol["file"], dtype="<f4").reshape(nz, ny, nx)
    return c, values


def run(f, settings):
    pvsupport.configure(f, settings)
    return pvsupport.fetch_result(f)


def vector_settings(c, **kw):
    return pvsupport.FilterSettings(
        array="f", bins=c["bins"], size=tuple(c["size"]), scalar_range=tuple(c["range"]),
        camera=c["camera"], sample_distance=c["sample_distance"],
        unit_distance=c["unit_distance"], opacity_nodes=c["opacity"],
        channels=("depth_moment", "optical_depth"), **kw)


@pytest.mark.parametrize("name", CASES)
def test_matches_test_vectors(name):
    c, values = vector_case(name)
    src = trivial_producer(values, c["volume"]["origin"], c["volume"]["spacing"])
    f = NS["RayAttenuationFunction"](Input=src)
    out = run(f, vector_settings(c))
    W, H = c["size"]
    N = c["bins"]
    F = np.fromfile(VECTORS / (name + ".F.f32"), "<f4").reshape(H, W, N)
    T = np.fromfile(VECTORS / (name + ".T.f32"), "<f4").reshape(H, W)
    D = np.fromfile(VECTORS / (name + ".D.f32"), "<f4").reshape(H, W, N)
    Tau = np.fromfile(VECTORS / (name + ".Tau.f32"), "<f4").reshape(H, W, N)
    assert out["attenuation"].shape == (H, W, N)
    assert np.abs(out["attenuation"] - F).max() < 1e-5
    assert np.abs(out["transmittance"] - T).max() < 1e-5
    assert (np.abs(out["depth_moment"] - D) / np.maximum(1, np.abs(D))).max() < 1e-5
    assert (np.abs(out["optical_depth"] - Tau) / np.maximum(1, np.abs(Tau))).max() < 1e-5
    assert out["meta"]["timings"]["samples"] == c["samples"]
    simple.Delete(f)


def test_threads_give_identical_results():
    c, values = vector_case("persp_8bins")
    src = trivial_producer(values, c["volume"]["origin"], c["volume"]["spacing"])
    f = NS["RayAttenuationFunction"](Input=src)
    one = run(f, vector_settings(c, threads=1))
    two = run(f, vector_settings(c, threads=2))
    assert one["meta"]["timings"]["threads"] == 1
    assert two["meta"]["timings"]["threads"] == 2
    for k in ("attenuation", "transmittance", "depth_moment", "optical_depth"):
        assert np.array_equal(one[k], two[k]), k


@pytest.mark.parametrize("az,el,zoom,parallel", [(0, 0, 1, False), (35, 20, 1.5, False),
                                                 (-60, -30, 0.8, True)])
def test_default_camera_is_vtk_reset_camera(az, el, zoom, parallel):
    values = np.zeros((7, 5, 9), np.float32)
    origin, spacing = (-1.0, 0.5, 2.0), (0.25, 0.3, 0.2)
    src = trivial_producer(values, origin, spacing)
    f = NS["RayAttenuationFunction"](Input=src)
    out = run(f, pvsupport.FilterSettings(array="f", bins=2, size=(8, 6), azimuth=az,
                                          elevation=el, zoom=zoom, parallel=parallel))
    bounds = [origin[0], origin[0] + 8 * spacing[0], origin[1], origin[1] + 4 * spacing[1],
              origin[2], origin[2] + 6 * spacing[2]]
    ren = vtkRenderer()
    cam = vtkCamera()
    ren.SetActiveCamera(cam)
    ren.ResetCamera(bounds)
    cam.Azimuth(az)
    cam.Elevation(el)
    cam.OrthogonalizeViewUp()
    cam.Dolly(zoom)
    got = out["meta"]["camera"]
    assert np.allclose(got["focal_point"], cam.GetFocalPoint(), atol=1e-9)
    assert np.allclose(got["position"], cam.GetPosition(), atol=1e-9)
    assert np.allclose(got["view_up"], cam.GetViewUp(), atol=1e-9)
    assert got["view_angle"] == pytest.approx(cam.GetViewAngle())
    assert got["parallel_scale"] == pytest.approx(cam.GetParallelScale() / zoom)
    assert got["parallel_projection"] == parallel


def test_magnitude_component_equals_numpy_magnitude():
    c, values = vector_case("persp_8bins")
    vec = np.stack([values, 0.5 * values, np.full_like(values, 0.25)], axis=-1)
    mag = np.sqrt((vec.astype(np.float64) ** 2).sum(-1)).astype(np.float32)
    a = trivial_producer(vec, c["volume"]["origin"], c["volume"]["spacing"])
    b = trivial_producer(mag, c["volume"]["origin"], c["volume"]["spacing"])
    fa = NS["RayAttenuationFunction"](Input=a)
    fb = NS["RayAttenuationFunction"](Input=b)
    s = vector_settings(c, component=-1)
    s.scalar_range = (0.0, 6.0)
    ra = run(fa, s)
    s.component = 0
    rb = run(fb, s)
    assert np.abs(ra["attenuation"] - rb["attenuation"]).max() < 1e-5
    # component 1 of the vector is half the scalar field
    s.component = 1
    s.scalar_range = (-1.5, 2.0)
    s.opacity_nodes = [[x / 2, a_] for x, a_ in c["opacity"]]
    r1 = run(fa, s)
    assert r1["attenuation"].sum() > 0


def test_dvr_mode_with_bin_colours_equals_reconstruction():
    c, values = vector_case("persp_inside_16bins_channels")
    src = trivial_producer(values, c["volume"]["origin"], c["volume"]["spacing"])
    f = NS["RayAttenuationFunction"](Input=src)
    g = NS["RayAttenuationFunction"](Input=src)
    s = vector_settings(c)
    ra = run(f, s)
    pvsupport.configure(g, pvsupport.FilterSettings(**{**s.__dict__, "channels": ()}))
    rgb_points = [[-2.5, 0.1, 0.2, 0.9], [0.0, 0.9, 0.9, 0.2], [4.0, 0.8, 0.1, 0.1]]
    g.OutputMode = 1
    g.PerBinColors = 1
    g.ColorFunction = pvsupport.color_proxy(rgb_points)
    rg = pvsupport.fetch_result(g)
    centers = raf.bin_centers(c["bins"], c["range"])
    colors = raf.color_function(rgb_points)(centers)
    recon = np.einsum("hwk,kc->hwc", ra["attenuation"].astype(np.float64), colors)
    assert np.abs(recon - rg["rgb"]).max() < 1e-4
    assert np.abs(rg["transmittance"] - ra["transmittance"]).max() < 1e-6


def test_rows_are_upright_in_vtk_order():
    # A volume bright only in its top half (y > centre) seen from +z: VTK row 0 (bottom) dark,
    # store row 0 (top) bright.
    values = np.zeros((5, 9, 5), np.float32)
    values[:, 6:, :] = 1.0
    src = trivial_producer(values, (0, 0, 0), (1, 1, 1))
    f = NS["RayAttenuationFunction"](Input=src)
    pvsupport.configure(f, pvsupport.FilterSettings(array="f", bins=1, size=(4, 8), camera={
        "position": [2, 4, 20], "focal_point": [2, 4, 2], "view_up": [0, 1, 0],
        "parallel_projection": True, "parallel_scale": 4}, scalar_range=(0, 1)))
    f.UpdatePipeline()
    vtk_image = sm.Fetch(f, 0)
    F_vtk = vtk_to_numpy(vtk_image.GetPointData().GetArray("attenuation")).reshape(8, 4)
    assert F_vtk[0].max() < 1e-6 and F_vtk[-1].min() > 0.1
    top = pvsupport.fetch_result(f)["attenuation"][..., 0]
    assert top[0].min() > 0.1 and top[-1].max() < 1e-6


def expect_error(f, fragment):
    with pytest.raises(raf.RafError) as info:
        pvsupport.fetch_result(f)
    assert fragment in str(info.value), str(info.value)


def test_bad_input_gives_clear_errors():
    c, values = vector_case("persp_8bins")
    src = trivial_producer(values, c["volume"]["origin"], c["volume"]["spacing"])
    f = NS["RayAttenuationFunction"](Input=src)
    good = vector_settings(c)
    pvsupport.configure(f, good)
    f.NumberOfBins = 300
    expect_error(f, "outside 1..256")
    pvsupport.configure(f, good)
    f.Scalars = ["POINTS", "nope"]
    expect_error(f, "no point array named 'nope'")
    pvsupport.configure(f, good)
    f.ScalarRange = [2.0, 1.0]
    expect_error(f, "inverted")
    pvsupport.configure(f, good)
    f.Position = f.FocalPoint
    expect_error(f, "position equals the focal point")
    pvsupport.configure(f, good)
    f.ViewUp = [a - b for a, b in zip(c["camera"]["focal_point"], c["camera"]["position"])]
    expect_error(f, "parallel to the view direction")
    pvsupport.configure(f, good)
    f.ImageSize = [0, 10]
    expect_error(f, "image size")
    pvsupport.configure(f, good)
    f.ImageSize = [16000, 16000]
    f.NumberOfBins = 256
    expect_error(f, "GiB")
    # A cell array selected as cells is refused. (Selected as points, ParaView's own post
    # filter converts it to point data before the filter sees it, as it does for every filter.)
    cell = trivial_producer(values[:-1, :-1, :-1], (0, 0, 0), (1, 1, 1), name="f", cell=True)
    g = NS["RayAttenuationFunction"](Input=cell)
    pvsupport.configure(g, good)
    g.Scalars = ["CELLS", "f"]
    expect_error(g, "is cell data")


def test_nan_values_follow_the_conventions():
    c, values = vector_case("persp_8bins")
    values = values.copy()
    values[3:5, 4:6, 5:9] = np.nan
    src = trivial_producer(values, c["volume"]["origin"], c["volume"]["spacing"])
    f = NS["RayAttenuationFunction"](Input=src)
    s = vector_settings(c)
    s.scalar_range = None  # automatic: the finite range
    out = run(f, s)
    assert np.isfinite(out["attenuation"]).all()
    total = out["attenuation"].sum(-1) + out["transmittance"]
    assert np.abs(total - 1).max() < 1e-5
    finite = values[np.isfinite(values)]
    assert out["meta"]["range"] == pytest.approx([finite.min(), finite.max()])


def test_optical_depth_moments_of_a_constant_volume():
    """ComputeOpticalDepthMoments (channel optical_depth_moments): a constant volume in
    [-1, 1]^3 seen down z in parallel from z = 10, dt = 1/8, opacity 0.3 everywhere: every ray
    takes the samples t = m / 8, m = 72..88, each of optical depth -(dt/u) ln(0.7); the moments
    are measured from the box's front view depth 9 (field data raf_moment_origin), so
    M1 = tau sum (t - 9) and M2 = tau sum (t - 9)^2 in the one bin; the four depth layers carry
    the moments of their samples, which add up to the ray's."""
    values = np.ones((9, 9, 9), np.float32)
    src = trivial_producer(values, (-1.0, -1.0, -1.0), (0.25, 0.25, 0.25))
    f = NS["RayAttenuationFunction"](Input=src)
    camera = {"position": [0.0, 0.0, 10.0], "focal_point": [0.0, 0.0, 0.0],
              "view_up": [0.0, 1.0, 0.0], "view_angle": 10.0, "parallel_projection": True,
              "parallel_scale": 0.5}
    s = pvsupport.FilterSettings(array="f", bins=2, size=(5, 4), scalar_range=(0.0, 2.0),
                                 camera=camera, sample_distance=0.125, unit_distance=0.5,
                                 opacity_nodes=[[0.0, 0.3], [2.0, 0.3]],
                                 channels=("optical_depth_moments",), depth_layers=4)
    out = run(f, s)
    assert f.ComputeOpticalDepthMoments == 1 and f.ComputeOpticalDepth == 1
    t = np.arange(72, 89) / 8.0
    tau = -(0.125 / 0.5) * math.log(1.0 - 0.3)
    assert out["meta"]["moment_origin"] == pytest.approx(9.0, abs=1e-12)
    np.testing.assert_allclose(out["optical_depth"][..., 1], tau * len(t), rtol=1e-6)
    np.testing.assert_allclose(out["optical_depth_moment1"][..., 1], tau * (t - 9).sum(), rtol=1e-6)
    np.testing.assert_allclose(out["optical_depth_moment2"][..., 1], tau * ((t - 9) ** 2).sum(),
                               rtol=1e-6)
    assert not out["optical_depth_moment1"][..., 0].any()
    layers = out["layers"]
    assert len(layers) == 4
    for name in ("optical_depth", "optical_depth_moment1", "optical_depth_moment2"):
        total = sum(np.asarray(l[name], np.float64) for l in layers)
        np.testing.assert_allclose(total, out[name], rtol=1e-6, atol=1e-7)
    simple.Delete(f)
