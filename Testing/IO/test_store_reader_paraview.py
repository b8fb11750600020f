"""The plugin's RAF store reader and writer in pvpython, against raf.open.

Run inside pvpython (``Testing/paraview/run_pytest.py``): stores written by the Python package in
every encoding are opened as a user opens them (``OpenDataFile`` on raf.json or meta.json, which
picks the plugin's RAFStoreReader), and the image ParaView gets (VTK rows bottom to top) must be
the entry raf.open reads, with the entry's metadata as field data and its times as the reader's
time steps. The writer proxy writes the RayAttenuation filter's output, and a reader's output,
as stores that raf.open reads back.
"""

import json

import numpy as np
import pytest

from paraview import servermanager as sm
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy

import raf
from raf import pvsupport

simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
ENCODINGS = ("float32", "png16", "png8", "gmm", "gmm-fixed", "kde", "png16-log")


def entry(time_step, view, seed, height=6, width=9, bins=5, ground_truth=True):
    rng = np.random.default_rng(seed)
    F = rng.uniform(0.0, 0.2, size=(height, width, bins))
    T = 1.0 - F.sum(axis=2)
    fields = dict(time_step=time_step, view=view, time=0.5 * time_step, attenuation=F,
                  transmittance=T, depth_moment=F * 3.0, optical_depth=F * 2.0,
                  meta={"range": [-1.0, 3.0], "array": "density",
                        "camera": {"position": [0.0, 1.0, 5.0], "focal_point": [0.0, 0.0, 0.0],
                                   "view_up": [0.0, 1.0, 0.0], "view_angle": 30.0,
                                   "parallel_projection": False, "parallel_scale": 1.0},
                        "opacity": [[-1.0, 0.0], [3.0, 0.5]],
                        "sample_distance": 0.25, "unit_distance": 1.0})
    if ground_truth:
        fields["ground_truth"] = {"rgb": np.repeat(F.sum(axis=2)[..., None], 3, axis=2),
                                  "transmittance": T, "color": [[-1.0, 1.0, 1.0, 1.0]],
                                  "opacity": [[-1.0, 0.0], [3.0, 0.5]],
                                  "background": [0.0, 0.0, 0.0]}
    return fields


def series(path, encoding="float32"):
    raf.write_store(path, [entry(0, 0, 1), entry(1, 0, 2), entry(2, 0, 3, ground_truth=False),
                           entry(0, 1, 4)], encoding=encoding)
    return path


def image_of(proxy, time=None, **props):
    for k, v in props.items():
        setattr(proxy, k, v)
    errors = pvsupport.VtkErrors(proxy)
    try:
        proxy.UpdatePipeline() if time is None else proxy.UpdatePipeline(time)
        errors.check("RAFStoreReader")
    finally:
        errors.close()
    return sm.Fetch(proxy)


def arrays_of(image):
    """Point arrays in the store's order (row 0 on top), and the field data."""
    w, h, _ = image.GetDimensions()
    out = {}
    pd = image.GetPointData()
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(i)
        v = vtk_to_numpy(a).reshape(h, w, -1)[::-1]
        out[a.GetName()] = v[..., 0] if a.GetNumberOfComponents() == 1 else v
    fd = image.GetFieldData()
    fields = {}
    for i in range(fd.GetNumberOfArrays()):
        a = fd.GetAbstractArray(i)
        if a.IsA("vtkStringArray"):
            fields[a.GetName()] = a.GetValue(0)
        else:
            fields[a.GetName()] = vtk_to_numpy(a).tolist()
    return out, fields


def expected(e):
    want = {n: getattr(e, n) for n in ("attenuation", "transmittance", "depth_moment",
                                       "optical_depth")}
    if e.ground_truth is not None:
        want["ground_truth_rgb"] = e.ground_truth.rgb
        want["ground_truth_transmittance"] = e.ground_truth.transmittance
    return want


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_open_data_file_shows_the_entry_raf_open_reads(tmp_path, encoding):
    store = series(tmp_path / ("s-%s.raf" % encoding), encoding)
    reader = simple.OpenDataFile(str(store / "raf.json"))
    assert reader is not None and reader.GetXMLName() == "RAFStoreReader"
    got, fields = arrays_of(image_of(reader, TimeStep=1, View=0))
    want = expected(raf.open(store).entry(1, 0))
    assert set(got) == set(want)
    for name, w in want.items():
        atol = 0.0 if encoding in ("float32", "png16", "png8") else 2e-7
        np.testing.assert_allclose(got[name], w, rtol=0, atol=atol, err_msg=name)
        assert got[name].dtype == np.float32
    assert fields["raf_bins"] == [5.0] and fields["raf_range"] == [-1.0, 3.0]
    assert fields["raf_row_order"] == "bottom_to_top"
    assert fields["raf_camera"] == [0.0, 1.0, 5.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 30.0, 0.0, 1.0]
    assert fields["raf_sampling"] == [0.25, 1.0]
    assert fields["raf_opacity"] == [[-1.0, 0.0], [3.0, 0.5]]
    assert fields["raf_encoding"] == encoding and fields["raf_time_step"] == [1.0]
    assert json.loads(fields["raf_meta"])["encoding"] == encoding
    simple.Delete(reader)


def test_time_follows_the_entries_of_the_view(tmp_path):
    store = series(tmp_path / "t.raf")
    reader = simple.OpenDataFile(str(store / "raf.json"))
    reader.UpdatePipelineInformation()
    assert list(reader.TimestepValues) == [0.0, 0.5, 1.0]
    s = raf.open(store)
    for t, step in ((0.0, 0), (0.5, 1), (0.7, 1), (5.0, 2), (-1.0, 0)):
        got, fields = arrays_of(image_of(reader, time=t))
        assert fields["raf_time_step"] == [float(step)], t
        np.testing.assert_array_equal(got["attenuation"], s.entry(step, 0).attenuation)
    got, fields = arrays_of(image_of(reader, View=1))
    assert fields["raf_view"] == [1.0]
    np.testing.assert_array_equal(got["transmittance"], s.entry(0, 1).transmittance)
    got, _ = arrays_of(image_of(reader, View=0, TimeStep=2, ReadGroundTruth=0))
    assert "ground_truth_rgb" not in got
    simple.Delete(reader)


def test_an_entry_opens_by_its_meta_json(tmp_path):
    store = series(tmp_path / "e.raf", "png8")
    reader = simple.OpenDataFile(str(store / "t000001_v000" / "meta.json"))
    assert reader.GetXMLName() == "RAFStoreReader"
    got, fields = arrays_of(image_of(reader))
    np.testing.assert_array_equal(got["attenuation"], raf.open(store).entry(1, 0).attenuation)
    simple.Delete(reader)


def test_a_damaged_store_is_an_error_naming_the_file(tmp_path):
    store = series(tmp_path / "bad.raf", "png16")
    png = store / "t000000_v000" / "attenuation" / "bin_002.png"
    png.write_bytes(png.read_bytes()[:-25])
    reader = sm.sources.RAFStoreReader(FileName=str(store / "raf.json"))
    with pytest.raises(raf.RafError, match="bin_002.png.*(truncated|corrupt)"):
        image_of(reader, TimeStep=0)
    reader.FileName = str(tmp_path / "nothing.raf" / "raf.json")
    with pytest.raises(raf.RafError, match="nothing.raf"):
        image_of(reader)
    simple.Delete(reader)


@pytest.mark.parametrize("encoding", ("float32", "png16", "kde", "png16-log"))
def test_the_writer_stores_the_filter_output(tmp_path, encoding):
    wavelet = simple.Wavelet(WholeExtent=[-6, 6, -6, 6, -6, 6])
    f = RayAttenuationFunction(Input=wavelet, Scalars=["POINTS", "RTData"],  # noqa: F821
                               NumberOfBins=6, ImageSize=[12, 9], ComputeOpticalDepth=1)
    result = pvsupport.fetch_result(f)
    path = tmp_path / ("w-%s.raf" % encoding)
    writer = sm.writers.RAFStoreWriter(Input=f, FileName=str(path), ArrayName="RTData",
                                       Encoding=list(ENCODINGS).index(encoding), TimeStep=3,
                                       View=2)
    writer.UpdatePipeline()
    e = raf.open(path).entry(3, 2)
    assert e.encoding == encoding and e.meta["array"] == "RTData"
    assert e.meta["range"] == list(result["meta"]["range"])
    assert e.meta["camera"]["view_angle"] == result["meta"]["camera"]["view_angle"]
    assert e.meta["opacity"] == result["meta"]["opacity"]
    assert e.meta["timings"]["samples"] == result["meta"]["timings"]["samples"]
    assert e.channels == ("optical_depth",)
    if encoding == "float32":
        np.testing.assert_array_equal(e.attenuation, result["attenuation"])
        np.testing.assert_array_equal(e.optical_depth, result["optical_depth"])
    else:
        # png16 within half a quantum; png16-log within a factor exp(step / 2) = 1.002
        np.testing.assert_allclose(e.transmittance, result["transmittance"], atol=1e-4,
                                   rtol=2.1e-3 if encoding == "png16-log" else 1e-7)
        np.testing.assert_allclose(e.attenuation.sum(axis=2), result["attenuation"].sum(axis=2),
                                   atol=1e-3, rtol=2.1e-3 if encoding == "png16-log" else 1e-7)
    # Appending a second view to the same store.
    writer.Append = 1
    writer.View = 3
    writer.UpdatePipeline()
    assert [(x.time_step, x.view) for x in raf.open(path)] == [(3, 2), (3, 3)]
    for p in (writer, f, wavelet):
        simple.Delete(p)


def test_the_writer_defaults_to_the_tables_encoding(tmp_path):
    """The writer's Encoding is the options table's default in the server-manager XML (the
    constructor's: paraview.cxx.StoreWriter.DefaultEncodingIsTheTables), and its store of the filter's F and T stays within 2/255 of
    the float32 store of the same output under opacity factors 0.2-2."""
    from raf import options

    index = list(raf.ENCODINGS).index(options.DEFAULT_ENCODING)
    wavelet = simple.Wavelet(WholeExtent=[-10, 10, -10, 10, -10, 10])
    f = RayAttenuationFunction(Input=wavelet, Scalars=["POINTS", "RTData"],  # noqa: F821
                               NumberOfBins=16, ImageSize=[40, 32])
    paths = {}
    for name, props in (("default", {}), ("float32", {"Encoding": 0})):
        paths[name] = tmp_path / ("%s.raf" % name)
        writer = sm.writers.RAFStoreWriter(Input=f, FileName=str(paths[name]),
                                           ArrayName="RTData", **props)
        if name == "default":
            assert writer.SMProxy.GetProperty("Encoding").GetElement(0) == index
        writer.UpdatePipeline()
        simple.Delete(writer)
    a, b = raf.open(paths["default"]).single(), raf.open(paths["float32"]).single()
    assert a.encoding == options.DEFAULT_ENCODING and b.encoding == "float32"
    assert {r["encoding"] for r in a.meta["arrays"].values()} == {options.DEFAULT_ENCODING}
    half = np.arange(16) < 8
    for s in (None, 0.2, 0.5, 2.0, np.where(half, 0.2, 2.0), np.where(half, 2.0, 0.2)):
        for bg in ((0, 0, 0), (1, 1, 1)):
            got, want = (raf.to_uint8(np.clip(raf.reconstruct(e, "viridis", bg, opacity_scale=s,
                                                              method="layers"), 0, 1))
                         for e in (a, b))
            assert np.abs(got.astype(int) - want.astype(int)).max() <= 2, (s, bg)
    for p in (f, wavelet):
        simple.Delete(p)


def test_a_store_read_and_written_again_is_the_same(tmp_path):
    store = series(tmp_path / "src.raf")
    reader = sm.sources.RAFStoreReader(FileName=str(store / "raf.json"), TimeStep=1)
    out = tmp_path / "copy.raf"
    writer = sm.writers.RAFStoreWriter(Input=reader, FileName=str(out), TimeStep=1, Encoding=0)
    writer.UpdatePipeline()
    a, b = raf.open(store).entry(1, 0), raf.open(out).entry(1, 0)
    for name in ("attenuation", "transmittance", "depth_moment", "optical_depth"):
        np.testing.assert_array_equal(getattr(b, name), getattr(a, name), err_msg=name)
    for key in ("range", "array", "camera", "opacity", "sample_distance", "unit_distance"):
        assert b.meta[key] == a.meta[key], key
    assert b.time == a.time == 0.5
    # Without Overwrite the store is not replaced.
    errors = pvsupport.VtkErrors(writer)
    writer.UpdatePipeline()
    with pytest.raises(raf.RafError, match="a RAF store already exists there"):
        errors.check("RAFStoreWriter")
    errors.close()
    for p in (writer, reader):
        simple.Delete(p)
