"""Depth layers through the plugin's store writer and reader (issue 14, item 1), in pvpython.

The truth is independent of the code under test: the RayAttenuation filter's own output (its
layer_NN_* arrays with DepthLayers 4, and the same filter with DepthLayers 1 for the unlayered
RAF), the Python writer's store of that output in the same encoding, and raf.reconstruct.

- Writer: the filter's output written by RAFStoreWriter (the C++ writer) in every encoding (all
  nine, the default png-depth included) is read by raf.open with its 4 layers and boundaries;
  in float32 the layers are the filter's exactly and compose to the unlayered filter output
  within 1e-6; in every lossy encoding each layer is within its encoding's documented bound of
  the filter's layer and the layers compose within that bound carried through the compositing
  operator of the filter's layers composed (Testing/layers/layer_bounds.py); in every encoding
  they equal the Python writer's store of the same output (exactly where the encoding is
  elementwise, as the cross-language test holds for plain entries). With depth channels
  png-light and png-depth store png16-log; without them (the generator's default channels)
  every layer holds their own codes, in its own planes, through the writer and the reader.
- Reader: a layered store written by the Python package, opened with File > Open
  (RAFStoreReader, the C++ reader), gives the layers as the filter does (layer_NN_* and
  raf_layer_boundaries), and RAF Recolor with method 'layered' (and 'auto') on it equals
  raf.reconstruct(..., method='layered') within 1e-5 in every encoding (the brief: 1/255).
- With the optical-depth moments in the layers, RAF Recolor 'layered' modulates every interval
  with the spread model as raf.reconstruct does (within 1e-6, and 1/255 in the 8-bit colours).
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from paraview import servermanager as sm
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy

import raf
from raf import depthlayers, modulation, pvsupport
from raf.encodings import ENCODINGS as ALL_ENCODINGS

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "layers"))
import layer_bounds  # noqa: E402

simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
NS = globals()
#: in the order of the writer's Encoding property (Python/raf/options.json)
ENCODINGS = ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log", "png-light",
             "png-depth")
LIGHT_AND_DEPTH = ("png-light", "png-depth")
NAMES = ("attenuation", "transmittance", "depth_moment", "optical_depth")
LAYERS = 4
BINS = 8


def make_filter(layers, **channels):
    """A Wavelet source and the filter over it with `layers` depth layers and the channel
    properties `channels` (default: ComputeDepthMoment and ComputeOpticalDepth)."""
    channels = channels or dict(ComputeDepthMoment=1, ComputeOpticalDepth=1)
    src = simple.Wavelet(WholeExtent=[-8, 8, -8, 8, -8, 8])
    f = NS["RayAttenuationFunction"](Input=src, Scalars=["POINTS", "RTData"], NumberOfBins=BINS,
                                      ImageSize=[28, 20], Azimuth=30, Elevation=20,
                                      DepthLayers=layers, TransferFunctionMode="Preset",
                                      Preset="Cool to Warm", **channels)
    return src, f


@pytest.fixture(scope="module")
def filters():
    src, layered = make_filter(LAYERS)
    src1, plain = make_filter(1)
    r = pvsupport.fetch_result(layered)
    r1 = pvsupport.fetch_result(plain)
    assert len(r["layers"]) == LAYERS and "layers" not in r1
    yield layered, r, r1
    for p in (layered, src, plain, src1):
        simple.Delete(p)


def python_store(path, r, encoding, names=NAMES):
    """The Python writer's store of the filter result ``r`` (its arrays ``names``)."""
    raf.write_store(path, [dict(
        time_step=0, time=0.0, view=0, **{n: r[n] for n in names},
        layers=[{n: l[n] for n in names} for l in r["layers"]],
        layer_boundaries=r["meta"]["layer_boundaries"],
        meta={"range": list(r["meta"]["range"]), "opacity": r["meta"]["opacity"],
              "camera": r["meta"]["camera"]})], encoding=encoding)
    return raf.open(path).single()


def relative_error(got, want):
    got, want = np.asarray(got, np.float64), np.asarray(want, np.float64)
    finite = np.isfinite(want)
    assert np.array_equal(np.isfinite(got), finite)
    if not finite.any():
        return 0.0
    return float(np.max(np.abs(got[finite] - want[finite]) / np.maximum(1.0, np.abs(want[finite]))))


def tolerances(encoding, channels=True):
    """How far two writers' stores of the same floats may decode apart (as for plain entries in
    test_cross_language.py): 0 where the encoding is elementwise; a quantum of a fit; one
    log step where C's log and numpy's round a code differently (png16-log, and png-light and
    png-depth with depth channels, which store png16-log then); one code of png-light's and
    png-depth's own codes without channels (C's pow and exp against numpy's)."""
    log = encoding == "png16-log" or (channels and encoding in LIGHT_AND_DEPTH)
    if log:
        return 0.0, 0.02
    if encoding in LIGHT_AND_DEPTH:
        return 0.002, 0.0
    return (0.0 if encoding in ("float32", "png16", "png8") else 1e-4), 0.0


def test_every_encoding_is_tested():
    assert list(ENCODINGS) == list(ALL_ENCODINGS)


def write_with_plugin(f, path, encoding):
    """Write the filter f's output to path with the plugin's store writer (no VTK error allowed)."""
    writer = sm.writers.RAFStoreWriter(Input=f, FileName=str(path), ArrayName="RTData",
                                       Encoding=list(ENCODINGS).index(encoding), TimeStep=0)
    errors = pvsupport.VtkErrors(writer)
    try:
        writer.UpdatePipeline()
        errors.check("RAFStoreWriter")
    finally:
        errors.close()
    simple.Delete(writer)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_the_writer_stores_the_filter_layers(filters, tmp_path, encoding):
    f, r, r1 = filters
    path = tmp_path / ("cpp-%s.raf" % encoding)
    write_with_plugin(f, path, encoding)
    e = raf.open(path).single()
    assert e.encoding == encoding and e.depth_layers == LAYERS
    assert e.layer_boundaries == list(r["meta"]["layer_boundaries"])
    assert tuple(e.channels) == ("depth_moment", "optical_depth")
    assert "depth_layers" in e.meta and e.meta["depth_layers"]["depth"] == "view"
    if encoding == "float32":
        for l, layer in enumerate(e.layers):
            for n in NAMES:
                np.testing.assert_array_equal(getattr(layer, n), r["layers"][l][n],
                                              err_msg="layer %d %s" % (l, n))
        composed = depthlayers.compose(e.layers)
        for n in NAMES:
            assert relative_error(composed[n], r1[n]) <= 1e-6, n
            np.testing.assert_array_equal(getattr(e, n), r1[n], err_msg=n)
    else:
        # held to the encoding's own bound against the filter's float32 layers (composed:
        # carried through the operator), not against the lossy store itself
        held = "png16-log" if encoding in LIGHT_AND_DEPTH else encoding
        assert {layer_bounds.record_encoding(r["attenuation"])
                for r in e.meta["depth_layers"]["arrays"]} == {held}
        truth = python_store(tmp_path / "f32.raf", r, "float32")
        worst = layer_bounds.check_layers(e, truth, "C++ " + encoding)
        assert max(worst.values()) > 0, worst
    # The Python writer's store of the same output, in the same encoding.
    py = python_store(tmp_path / ("py-%s.raf" % encoding), r, encoding)
    atol, rtol = tolerances(encoding)
    for l, (a, b) in enumerate(zip(e.layers, py.layers)):
        for n in NAMES:
            np.testing.assert_allclose(getattr(a, n), getattr(b, n), atol=atol, rtol=rtol,
                                       err_msg="%s layer %d %s" % (encoding, l, n))
    for n in NAMES:
        np.testing.assert_allclose(getattr(e, n), getattr(py, n), atol=atol, rtol=rtol,
                                   err_msg="%s %s" % (encoding, n))


def reader_image(path):
    reader = simple.OpenDataFile(str(path / "raf.json"))
    assert reader.GetXMLName() == "RAFStoreReader"
    reader.UpdatePipeline()
    return reader, sm.Fetch(reader)


def recolored(rc):
    rc.UpdatePipeline()
    img = sm.Fetch(rc)
    w, h, _ = img.GetDimensions()
    return vtk_to_numpy(img.GetPointData().GetArray("reconstruction")).reshape(h, w, 3)[::-1] \
        .astype(np.float64)


def colour_maps(entry):
    """One colour map on both sides, over the entry's range: ParaView's lookup table and raf's
    transfer function (a named preset's table and raf's differ by ~1e-3)."""
    s0, s1 = entry.range
    points = [(s0, 0.1, 0.0, 0.6), (0.5 * (s0 + s1), 0.9, 0.7, 0.1), (s1, 0.8, 0.0, 0.1)]
    lut = sm.rendering.PVLookupTable(ColorSpace="RGB", RGBPoints=[v for p in points for v in p])
    tf = raf.TransferFunction(name="rgb", color_space="RGB", data_units=True, rgb_points=points)
    return lut, tf


def recolour_by_factors(reader, lut, factors, method):
    """The RayAttenuationRecolor filter on the reader, per-bin opacity factors, ``method``."""
    return NS["RayAttenuationRecolor"](Input=reader, LookupTable=lut,
                                       OpacityModulation="Per-bin factors",
                                       BinOpacityScales=list(factors), Method=method)


def check_reader_and_recolour(img, reader, e, encoding, names):
    """The reader's output ``img`` of store entry ``e`` holds the layers as the filter outputs
    them, equal to raf.open's decoding, and RAF Recolor 'layered' and 'auto' on ``reader``
    equal raf.reconstruct(..., method='layered'). Returns (that image, its colours, factors)."""
    w, h, _ = img.GetDimensions()
    pd = img.GetPointData()
    # the layers as the filter outputs them, equal to raf.open's decoding
    atol = 0.0 if encoding in ("float32", "png16", "png8") else 2e-7
    for l, layer in enumerate(e.layers):
        for n in names:
            a = pd.GetArray("layer_%02d_%s" % (l, n))
            assert a is not None, (l, n)
            got = vtk_to_numpy(a).reshape(h, w, -1)[::-1]
            want = np.asarray(getattr(layer, n)).reshape(h, w, -1)
            np.testing.assert_allclose(got, want, rtol=0, atol=atol, err_msg="layer %d %s" % (l, n))
    assert pd.GetArray("layer_%02d_attenuation" % LAYERS) is None
    bounds = vtk_to_numpy(img.GetFieldData().GetArray("raf_layer_boundaries")).tolist()
    assert bounds == e.layer_boundaries
    factors = np.linspace(2.5, 0.2, BINS)
    lut, tf = colour_maps(e)
    want = raf.reconstruct(e, tf, opacity_scale=factors, method="layered")
    # the reader decodes the floats raf.open does (within 2e-7 for the fits): far inside 1/255
    tol = 1e-5
    for method in ("layered", "auto"):
        rc = recolour_by_factors(reader, lut, factors, method)
        got = recolored(rc)
        err = np.abs(got - want).max()
        assert err <= tol, "%s %s: %.3g > %.3g" % (encoding, method, err, tol)
        simple.Delete(rc)
    return want, tf, factors


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_a_layered_store_opened_recolours_with_the_layered_method(filters, tmp_path, encoding):
    _, r, _ = filters
    path = tmp_path / ("py-%s.raf" % encoding)
    e = python_store(path, r, encoding)
    reader, img = reader_image(path)
    want, tf, factors = check_reader_and_recolour(img, reader, e, encoding, NAMES)
    single = raf.reconstruct(e, tf, opacity_scale=factors, method="consistent")
    assert np.abs(want - single).max() > 1e-3, "the layers made no difference to the model"
    simple.Delete(reader)


@pytest.fixture(scope="module")
def filter_without_channels():
    """The filter with 4 depth layers and no depth channels (what the generator computes by
    default, so what png-light and png-depth code themselves)."""
    src, f = make_filter(LAYERS, ComputeDepthMoment=0, ComputeOpticalDepth=0)
    r = pvsupport.fetch_result(f)
    assert len(r["layers"]) == LAYERS and "optical_depth" not in r
    yield f, r
    for p in (f, src):
        simple.Delete(p)


@pytest.mark.parametrize("encoding", LIGHT_AND_DEPTH)
def test_light_and_depth_codes_in_every_layer(filter_without_channels, tmp_path, encoding):
    """Without depth channels RAFStoreWriter stores every layer's F and T in png-light's or
    png-depth's own codes (each layer an attenuation function), in the layer's own planes:
    within the encoding's bound of the filter's layers (composed: of the filter's layers
    composed), equal to the Python writer's store within one code; RAFStoreReader gives them
    back as raf.open decodes them and RAF Recolor 'layered' and 'auto' equal raf.reconstruct."""
    f, r = filter_without_channels
    names = ("attenuation", "transmittance")
    path = tmp_path / "cpp.raf"
    write_with_plugin(f, path, encoding)
    e = raf.open(path).single()
    assert e.encoding == encoding and e.depth_layers == LAYERS and tuple(e.channels) == ()
    for l, records in enumerate(e.meta["depth_layers"]["arrays"]):
        assert sorted(records) == list(names), records
        assert {layer_bounds.record_encoding(x) for x in records.values()} == {encoding}, records
        assert all(n.startswith("layer_%02d/" % l) for n in records["attenuation"]["files"])
        if encoding == "png-depth":  # T has no plane: the layer's own F planes
            assert records["transmittance"]["files"] == records["attenuation"]["files"]
        else:
            assert records["attenuation"]["transmittance"].startswith("layer_%02d/" % l)
    truth = python_store(tmp_path / "f32.raf", r, "float32", names)
    worst = layer_bounds.check_layers(e, truth, "C++ " + encoding)
    assert max(worst.values()) > 0, worst
    py = python_store(tmp_path / "py.raf", r, encoding, names)
    atol, rtol = tolerances(encoding, channels=False)
    for l, (a, b) in enumerate(zip(e.layers, py.layers)):
        for n in names:
            np.testing.assert_allclose(getattr(a, n), getattr(b, n), atol=atol, rtol=rtol,
                                       err_msg="%s layer %d %s" % (encoding, l, n))
    reader, img = reader_image(path)
    check_reader_and_recolour(img, reader, e, encoding, names)
    simple.Delete(reader)


def test_a_layered_store_read_and_written_again_keeps_its_layers(filters, tmp_path):
    _, r, _ = filters
    src = tmp_path / "src.raf"
    e = python_store(src, r, "float32")
    reader = sm.sources.RAFStoreReader(FileName=str(src / "raf.json"))
    out = tmp_path / "copy.raf"
    writer = sm.writers.RAFStoreWriter(Input=reader, FileName=str(out), TimeStep=0, Encoding=0)
    errors = pvsupport.VtkErrors(writer)
    try:
        writer.UpdatePipeline()
        errors.check("RAFStoreWriter")
    finally:
        errors.close()
    c = raf.open(out).single()
    assert c.depth_layers == LAYERS and c.layer_boundaries == e.layer_boundaries
    for a, b in zip(c.layers, e.layers):
        for n in NAMES:
            np.testing.assert_array_equal(getattr(a, n), getattr(b, n), err_msg=n)
    assert c.meta["camera"] == e.meta["camera"]
    for p in (writer, reader):
        simple.Delete(p)


MOMENTS = ("optical_depth", "optical_depth_moment1", "optical_depth_moment2")


@pytest.mark.parametrize("encoding", ("float32", "png16", "png16-log"))
def test_the_optical_depth_moments_pass_through_writer_and_reader(tmp_path, encoding):
    """ComputeOpticalDepthMoments: RAFStoreWriter stores the filter's moments (entry and
    layers) and raf_moment_origin as moment_origin (in float32 exactly the filter's arrays; in
    every encoding what the Python writer makes of the same output), and RAFStoreReader gives
    them back as the filter's arrays and field data."""
    src, f = make_filter(LAYERS, ComputeOpticalDepthMoments=1)
    r = pvsupport.fetch_result(f)
    assert all(n in r for n in MOMENTS) and all(n in r["layers"][1] for n in MOMENTS)
    origin = r["meta"]["moment_origin"]
    path = tmp_path / "cpp.raf"
    write_with_plugin(f, path, encoding)
    e = raf.open(path).single()
    assert tuple(e.channels) == ("optical_depth", "optical_depth_moments")
    assert e.moment_origin == origin
    py = raf.open(_moment_python_store(tmp_path / "py.raf", r, encoding)).single()
    atol, rtol = tolerances(encoding)
    for n in MOMENTS:
        if encoding == "float32":
            np.testing.assert_array_equal(getattr(e, n), r[n], err_msg=n)
            for l in range(LAYERS):
                np.testing.assert_array_equal(getattr(e.layers[l], n), r["layers"][l][n])
        np.testing.assert_allclose(getattr(e, n), getattr(py, n), atol=atol, rtol=rtol, err_msg=n)
        for l in range(LAYERS):
            np.testing.assert_allclose(getattr(e.layers[l], n), getattr(py.layers[l], n),
                                       atol=atol, rtol=rtol, err_msg="layer %d %s" % (l, n))
    reader, img = reader_image(path)
    w, h, _ = img.GetDimensions()
    pd = img.GetPointData()
    for n in MOMENTS:
        got = vtk_to_numpy(pd.GetArray(n)).reshape(h, w, -1)[::-1]
        np.testing.assert_array_equal(got, np.asarray(getattr(e, n)), err_msg=n)
        got = vtk_to_numpy(pd.GetArray("layer_02_" + n)).reshape(h, w, -1)[::-1]
        np.testing.assert_array_equal(got, np.asarray(e.layers[2].__getattribute__(n)), err_msg=n)
    assert vtk_to_numpy(img.GetFieldData().GetArray("raf_moment_origin")).tolist() == [origin]
    for p in (reader, f, src):
        simple.Delete(p)


def _moment_python_store(path, r, encoding):
    names = ("attenuation", "transmittance") + MOMENTS
    meta = {"range": list(r["meta"]["range"]), "opacity": r["meta"]["opacity"],
            "camera": r["meta"]["camera"], "moment_origin": r["meta"]["moment_origin"]}
    raf.write_store(path, [dict(time_step=0, time=0.0, view=0, **{n: r[n] for n in names},
                                layers=[{n: l[n] for n in names} for l in r["layers"]],
                                layer_boundaries=r["meta"]["layer_boundaries"], meta=meta)],
                    encoding=encoding)
    return path


@pytest.mark.parametrize("encoding", ("float32", "png16", "png16-log"))
def test_a_store_with_the_moments_recolours_with_the_spread_model(tmp_path, encoding):
    """A layered store with depth_moment, optical_depth and the optical-depth moments (the
    filter's output with ComputeOpticalDepthMoments, DepthLayers 4, as raf_generate.py
    --channels depth,tau,moments --depth-layers 4 writes it), written by the Python writer and
    opened with RAFStoreReader: RAF Recolor 'layered' and 'auto' equal raf.reconstruct(...,
    method='layered'), which modulates every interval with the spread model, within 1e-6 in the
    floats and 1/255 in the 8-bit colours; the same store without the moments reconstructs
    differently (so the recolour follows the moments, not the single-interval methods)."""
    src, f = make_filter(LAYERS, ComputeDepthMoment=1, ComputeOpticalDepthMoments=1)
    r = pvsupport.fetch_result(f)
    for p in (f, src):
        simple.Delete(p)
    names = NAMES + MOMENTS[1:]
    meta = {"range": list(r["meta"]["range"]), "opacity": r["meta"]["opacity"],
            "camera": r["meta"]["camera"], "moment_origin": r["meta"]["moment_origin"]}

    def store(path, arrays):
        raf.write_store(path, [dict(time_step=0, time=0.0, view=0, **{n: r[n] for n in arrays},
                                    layers=[{n: l[n] for n in arrays} for l in r["layers"]],
                                    layer_boundaries=r["meta"]["layer_boundaries"], meta=meta)],
                        encoding=encoding)
        return raf.open(path).single()

    path = tmp_path / ("moments-%s.raf" % encoding)
    e = store(path, names)
    assert "optical_depth_moments" in e.channels and e.depth_layers == LAYERS
    assert modulation.uses_spread(modulation.channels_of(e))
    factors = np.linspace(2.5, 0.2, BINS)
    lut, tf = colour_maps(e)
    want = raf.reconstruct(e, tf, opacity_scale=factors, method="layered")
    want8 = np.round(np.clip(want, 0.0, 1.0) * 255.0)
    plain = store(tmp_path / ("plain-%s.raf" % encoding), NAMES)
    without = raf.reconstruct(plain, tf, opacity_scale=factors, method="layered")
    assert np.abs(want - without).max() > 1e-3, "the moments made no difference to the model"
    reader, img = reader_image(path)
    pd = img.GetPointData()
    for n in MOMENTS[1:]:
        assert pd.GetArray("layer_%02d_%s" % (LAYERS - 1, n)) is not None, n
    for method in ("layered", "auto"):
        rc = recolour_by_factors(reader, lut, factors, method)
        got = recolored(rc)
        err = np.abs(got - want).max()
        assert err <= 1e-6, "%s %s: %.3g > 1e-6" % (encoding, method, err)
        out = sm.Fetch(rc)
        w, h, _ = out.GetDimensions()
        got8 = vtk_to_numpy(out.GetPointData().GetArray("colors")).reshape(h, w, 3)[::-1]
        err8 = np.abs(got8.astype(np.float64) - want8).max()
        assert err8 <= 1, "%s %s: 8-bit colours %d/255 apart" % (encoding, method, err8)
        simple.Delete(rc)
    simple.Delete(reader)
