"""How the RAF filters present themselves in ParaView (issue 11, item 5), in pvpython.

- The output lies in world space where the volume is seen: with a parallel default view, the
  pixels whose rays hit the volume are exactly those whose world position lies over the volume,
  so the image appears in place in the view the user has, without Reset Camera.
- The `raf_*` helper arrays are hidden from ParaView's array lists (vtkAbstractArray::GUI_HIDE)
  but still in the data, for the filter's output and the store reader's.
- The store reader names its pipeline source after the store directory (entry directory for a
  meta.json), uniquely, and keeps a name the user gave.
- The component of a vector array is chosen by name (X, Y, Z, Magnitude), as in ParaView's own
  filters.
"""
import numpy as np

from paraview import servermanager as sm
from paraview import simple
from vtkmodules.vtkCommonCore import vtkAbstractArray

import raf
from raf import pvsupport

simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
NS = globals()


def wavelet_raf(**props):
    src = simple.Wavelet(WholeExtent=[-10, 10, -10, 10, -10, 10])
    return NS["RayAttenuationFunction"](Input=src, Scalars=["POINTS", "RTData"], NumberOfBins=4,
                                         **props)


def test_the_image_lies_over_the_volume_it_shows():
    f = wavelet_raf(ImageSize=[60, 50], ParallelProjection=1, Zoom=0.8,
                    TransferFunctionMode="Explicit")
    f.OpacityFunction = pvsupport.opacity_proxy([(0.0, 0.2), (400.0, 0.2)])
    img = sm.Fetch(f)
    ox, oy, oz = img.GetOrigin()
    sx, sy, _ = img.GetSpacing()
    assert oz == 0.0, "the image plane is not through the focal point (the volume's centre)"
    assert abs(sx - sy) < 1e-12
    w, h, _ = img.GetDimensions()
    t = pvsupport.fetch_result(f)["transmittance"][::-1]  # VTK rows: bottom to top
    x = ox + sx * np.arange(w)
    y = oy + sy * np.arange(h)
    inside = (np.abs(x)[None, :] < 10 - sx) & (np.abs(y)[:, None] < 10 - sy)
    outside = (np.abs(x)[None, :] > 10 + sx) | (np.abs(y)[:, None] > 10 + sy)
    assert inside.any() and outside.any()
    assert (t[inside] < 0.99).all(), "pixels over the volume let all light through"
    assert (t[outside] == 1.0).all(), "pixels beside the volume are attenuated"
    b = f.GetDataInformation().GetBounds()
    assert b[0] < -10 and b[1] > 10, "the image does not cover the volume it shows: %s" % (b,)


def _helper_arrays(data):
    fd = data.GetFieldData()
    names = [fd.GetAbstractArray(i).GetName() for i in range(fd.GetNumberOfArrays())]
    return {n: fd.GetAbstractArray(n).GetInformation().Has(vtkAbstractArray.GUI_HIDE())
            for n in names if n.startswith("raf_")}


def test_helper_arrays_are_hidden_but_kept(tmp_path):
    f = wavelet_raf(ImageSize=[20, 16])
    hidden = _helper_arrays(sm.Fetch(f))
    assert {"raf_bins", "raf_range", "raf_camera", "raf_opacity"} <= set(hidden)
    assert all(hidden.values()), hidden
    store = tmp_path / "hidden.raf"
    simple.SaveData(str(store), proxy=f)
    reader = simple.OpenDataFile(str(store / "raf.json"))
    hidden = _helper_arrays(sm.Fetch(reader))
    assert {"raf_bins", "raf_range"} <= set(hidden) and all(hidden.values()), hidden


def _source_names():
    return sorted(name for name, _ in simple.GetSources())


def test_store_reader_is_named_after_the_store(tmp_path):
    f = wavelet_raf(ImageSize=[20, 16])
    store = tmp_path / "blobs_view.raf"
    simple.SaveData(str(store), proxy=f)
    before = set(_source_names())
    # File > Open registers a reader under the file's name (pqObjectBuilder::createReader).
    a = simple.OpenDataFile(str(store / "raf.json"), registrationName="raf.json")
    b = simple.OpenDataFile(str(store / "raf.json"), registrationName="raf.json")
    entry = next(p for p in store.iterdir() if p.is_dir())
    c = simple.OpenDataFile(str(entry / "meta.json"))  # pvpython's own name, RAFStoreReaderN
    mine = simple.OpenDataFile(str(store / "raf.json"), registrationName="my store")
    added = set(_source_names()) - before
    assert added == {"blobs_view.raf", "blobs_view.raf (2)", "blobs_view.raf/" + entry.name,
                     "my store"}, added
    for reader in (a, b, c, mine):
        reader.UpdatePipeline()
        assert reader.GetDataInformation().GetNumberOfPoints() == 20 * 16
    assert simple.FindSource("blobs_view.raf") is a


def test_component_is_chosen_by_name():
    src = simple.Wavelet(WholeExtent=[-6, 6, -6, 6, -6, 6])
    grad = simple.Gradient(Input=src, ScalarArray=["POINTS", "RTData"])
    f = NS["RayAttenuationFunction"](Input=grad, Scalars=["POINTS", "Gradient"], NumberOfBins=4,
                                      ImageSize=[16, 16])
    prop = f.GetProperty("Component").SMProperty
    grad.UpdatePipeline()
    domain = prop.FindDomain("vtkSMNumberOfComponentsDomain")
    texts = [domain.GetEntryText(i) for i in range(domain.GetNumberOfEntries())]
    assert texts == ["Magnitude", "X", "Y", "Z"] or texts == ["X", "Y", "Z", "Magnitude"], texts
    values = {domain.GetEntryText(i): domain.GetEntryValue(i)
              for i in range(domain.GetNumberOfEntries())}
    # "Magnitude" bins the vector length, "Y" the second component.
    f.Component = values["Magnitude"]
    mag = pvsupport.fetch_result(f)["meta"]["range"]
    f.Component = values["Y"]
    y = pvsupport.fetch_result(f)["meta"]["range"]
    data = sm.Fetch(grad).GetPointData().GetArray("Gradient")
    assert np.isclose(mag[1], data.GetMaxNorm(), rtol=1e-6)
    assert np.allclose(y, data.GetRange(1), rtol=1e-6)


def test_every_property_is_documented():
    """The panel's tooltips and help page come from each property's Documentation element."""
    import os
    import xml.etree.ElementTree as ET
    plugin = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "Plugin")
    missing = []
    for name in ("RayAttenuation.xml", "RAFRecolor.xml", "RAFStoreReader.xml"):
        for proxy in ET.parse(os.path.join(plugin, name)).getroot().iter():
            if not proxy.get("class"):
                continue
            for prop in proxy:
                if prop.tag.endswith("Property") and prop.get("panel_visibility") != "never":
                    doc = prop.find("Documentation")
                    if doc is None or len((doc.text or "").split()) < 4:
                        missing.append("%s %s.%s" % (name, proxy.get("name"), prop.get("name")))
    assert missing == [], missing
