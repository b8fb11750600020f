"""Reading and writing RAF stores: round trips, the on-disk layout of docs/format.md, validation
at open, and atomicity of the writers."""

import json
import os
import re
import shutil

import numpy as np
import pytest

import raf
import raf.atomic
import raf.writer.entrydir
from conftest import base_meta, entry_fields, listing


# --- round trip and layout -------------------------------------------------------------------

def test_round_trip_arrays_and_meta(tmp_path):
    fields = entry_fields(ground_truth=True, time=0.25)
    store = raf.write_store(tmp_path / "s.raf", [fields])
    e = store.entry(time_step=0, view=0)
    np.testing.assert_array_equal(e.attenuation, fields["attenuation"].astype(np.float32))
    np.testing.assert_array_equal(e.transmittance, fields["transmittance"].astype(np.float32))
    np.testing.assert_array_equal(e.depth_moment, fields["depth_moment"].astype(np.float32))
    np.testing.assert_array_equal(e.optical_depth, fields["optical_depth"].astype(np.float32))
    assert e.attenuation.dtype == np.float32 and e.attenuation.shape == (4, 5, 3)
    assert e.transmittance.shape == (4, 5)
    assert e.size == (5, 4) and e.bins == 3 and e.range == (0.0, 1.0)
    assert e.time_step == 0 and e.view == 0 and e.time == 0.25
    assert e.channels == ("depth_moment", "optical_depth")
    np.testing.assert_allclose(e.bin_centers, [1 / 6, 3 / 6, 5 / 6])
    np.testing.assert_allclose(e.bin_edges, [0.0, 1 / 3, 2 / 3, 1.0])
    # Every key the generator gave is in meta.json as given, beside the ones the writer adds.
    for key, value in base_meta().items():
        assert e.meta[key] == value
    assert e.meta["format"] == "raf-entry" and e.meta["format_version"] == 1
    assert e.meta["row_order"] == "top_to_bottom" and e.meta["encoding"] == "float32"
    assert e.meta["size"] == [5, 4] and e.meta["bins"] == 3
    assert e.meta["generator"].startswith("raf-python")


def test_payload_bytes_are_raw_little_endian_c_order(store_path):
    """Element (y, x, k) sits at float offset (y * W + x) * N + k, little-endian, no header."""
    e = raf.open(store_path)
    raw = (store_path / "t000000_v000" / "attenuation.f32").read_bytes()
    assert len(raw) == 4 * 4 * 5 * 3
    values = np.frombuffer(raw, dtype="<f4")
    H, W, N = e.attenuation.shape
    for y, x, k in ((0, 0, 0), (1, 2, 1), (3, 4, 2)):
        assert values[(y * W + x) * N + k] == e.attenuation[y, x, k]
    t = np.frombuffer((store_path / "t000000_v000" / "transmittance.f32").read_bytes(), "<f4")
    assert t[2 * W + 3] == e.transmittance[2, 3]


def test_layout_on_disk(store_path):
    index = json.loads((store_path / "raf.json").read_text())
    assert index == {"format": "raf-store", "format_version": 1,
                     "entries": [{"time_step": 0, "time": 0.0, "view": 0,
                                  "path": "t000000_v000"}]}
    assert listing(store_path / "t000000_v000") == sorted([
        "meta.json", "attenuation.f32", "transmittance.f32", "depth_moment.f32",
        "optical_depth.f32", "ground_truth_rgb.f32", "ground_truth_transmittance.f32",
        "ground_truth.png"])
    meta = json.loads((store_path / "t000000_v000" / "meta.json").read_text())
    assert meta["arrays"]["attenuation"] == {"file": "attenuation.f32", "dtype": "<f4",
                                             "shape": [4, 5, 3]}
    assert meta["arrays"]["transmittance"]["shape"] == [4, 5]
    assert meta["channels"] == ["depth_moment", "optical_depth"]
    assert set(meta["ground_truth"]) == {"arrays", "png", "color", "opacity", "background"}


def test_write_store_of_one_entry_without_a_list(tmp_path):
    store = raf.write_store(tmp_path / "s.raf", entry_fields(2, 1))
    assert [(e.time_step, e.view) for e in store] == [(2, 1)]
    assert len(raf.write_store(tmp_path / "empty.raf")) == 0


def test_entry_without_channels(tmp_path):
    store = raf.write_store(tmp_path / "s.raf", [entry_fields(channels=False)])
    assert store.depth_moment is None and store.optical_depth is None
    assert store.channels == ()
    assert listing(tmp_path / "s.raf" / "t000000_v000") == sorted(
        ["meta.json", "attenuation.f32", "transmittance.f32", "preview.png"])
    assert store.ground_truth is None


def test_ground_truth_round_trip(store_path):
    gt = raf.open(store_path).ground_truth
    fields = entry_fields(ground_truth=True)["ground_truth"]
    np.testing.assert_array_equal(gt.rgb, np.float32(fields["rgb"]))
    np.testing.assert_array_equal(gt.transmittance, np.float32(fields["transmittance"]))
    assert gt.color == fields["color"] and gt.opacity == fields["opacity"]
    assert gt.background == (1.0, 1.0, 1.0)
    # The PNG is rgb + T * background, quantised by round(clamp(c) * 255).
    expected = np.floor(np.clip(np.float64(gt.rgb) + np.float64(gt.transmittance)[..., None], 0, 1)
                        * 255 + 0.5).astype(np.uint8)
    np.testing.assert_array_equal(raf.read_png(gt.png), expected)
    np.testing.assert_allclose(gt.composite(), np.float64(gt.rgb) + gt.transmittance[..., None])


def test_ground_truth_png_choices(tmp_path):
    fields = entry_fields(ground_truth=True)
    fields["ground_truth"]["png"] = False
    e = raf.write_store(tmp_path / "a.raf", [fields]).single()
    assert e.ground_truth.png is None and "png" not in e.meta["ground_truth"]
    image = np.zeros((4, 5, 3), np.uint8)
    image[1, 2] = (10, 20, 30)
    fields["ground_truth"]["png"] = image
    e = raf.write_store(tmp_path / "b.raf", [fields]).single()
    np.testing.assert_array_equal(raf.read_png(e.ground_truth.png), image)


def test_optical_depth_may_be_infinite(tmp_path):
    fields = entry_fields()
    tau = fields["optical_depth"].copy()
    tau[0, 0, 1] = np.inf  # a sample of opacity 1 (conventions item 3)
    fields["optical_depth"] = tau
    e = raf.write_store(tmp_path / "s.raf", [fields]).single()
    assert np.isposinf(e.optical_depth[0, 0, 1])


def test_numpy_metadata_is_written_as_plain_json(tmp_path):
    fields = entry_fields()
    fields["meta"]["range"] = np.array([np.float32(0.0), np.float64(1.0)])
    fields["meta"]["component"] = np.int64(2)
    fields["meta"]["extra"] = {"note": "kept", "values": np.arange(3)}
    e = raf.write_store(tmp_path / "s.raf", [fields]).single()
    assert e.meta["range"] == [0.0, 1.0] and e.meta["component"] == 2
    assert e.meta["extra"] == {"note": "kept", "values": [0, 1, 2]}


def test_copy_an_entry_into_another_store(store_path, tmp_path):
    src = raf.open(store_path).single()
    copy = raf.append_entry(tmp_path / "copy.raf", src)
    np.testing.assert_array_equal(copy.attenuation, src.attenuation)
    np.testing.assert_array_equal(copy.ground_truth.rgb, src.ground_truth.rgb)
    np.testing.assert_array_equal(raf.read_png(copy.ground_truth.png),
                                  raf.read_png(src.ground_truth.png))
    moved = raf.append_entry(tmp_path / "copy.raf", raf.EntryData.from_entry(src, view=3))
    assert moved.view == 3 and moved.meta["camera"] == src.meta["camera"]


# --- opening ---------------------------------------------------------------------------------

def test_open_accepts_store_entry_and_files(store_path):
    assert isinstance(raf.open(store_path), raf.Store)
    assert isinstance(raf.open(store_path / "raf.json"), raf.Store)
    assert isinstance(raf.open(str(store_path)), raf.Store)
    e = raf.open(store_path / "t000000_v000")
    assert isinstance(e, raf.Entry) and e.bins == 3
    assert isinstance(raf.open(store_path / "t000000_v000" / "meta.json"), raf.Entry)


@pytest.mark.parametrize("target", ["missing", "file.txt", "emptydir"])
def test_open_rejects_non_stores(tmp_path, target):
    (tmp_path / "file.txt").write_text("x")
    (tmp_path / "emptydir").mkdir()
    with pytest.raises(raf.RafError, match=re.escape(str(tmp_path / target))):
        raf.open(tmp_path / target)


def test_payloads_load_lazily(store_path):
    e = raf.open(store_path).single()
    assert "attenuation" not in vars(e) and "rgb" not in vars(e.ground_truth)
    e.attenuation
    assert "attenuation" in vars(e)
    assert not e.attenuation.flags.writeable


def _edit_meta(path, change):
    meta_path = path / "t000000_v000" / "meta.json"
    meta = json.loads(meta_path.read_text())
    change(meta)
    meta_path.write_text(json.dumps(meta))
    return meta_path


def _edit_index(path, change):
    index_path = path / "raf.json"
    doc = json.loads(index_path.read_text())
    change(doc)
    index_path.write_text(json.dumps(doc))
    return index_path


def test_open_rejects_unknown_version(store_path):
    index = _edit_index(store_path, lambda d: d.update(format_version=2))
    with pytest.raises(raf.RafError, match=r"raf\.json: format_version 2 is not supported"):
        raf.open(store_path)
    assert str(index) in str(pytest.raises(raf.RafError, raf.open, store_path).value)


def test_open_rejects_unknown_entry_version(store_path):
    _edit_meta(store_path, lambda m: m.update(format_version=7))
    with pytest.raises(raf.RafError, match=r"meta\.json: format_version 7"):
        raf.open(store_path)


def test_open_rejects_wrong_format(store_path):
    _edit_index(store_path, lambda d: d.update(format="something-else"))
    with pytest.raises(raf.RafError, match="'format' must be 'raf-store'"):
        raf.open(store_path)


def test_open_rejects_truncated_payload(store_path):
    path = store_path / "t000000_v000" / "attenuation.f32"
    path.write_bytes(path.read_bytes()[:-4])
    with pytest.raises(raf.RafError, match=r"attenuation\.f32 is 236 bytes, expected 240.*truncated"):
        raf.open(store_path)


def test_open_rejects_oversized_payload(store_path):
    path = store_path / "t000000_v000" / "ground_truth_rgb.f32"
    path.write_bytes(path.read_bytes() + b"\0\0\0\0")
    with pytest.raises(raf.RafError, match=r"ground_truth_rgb\.f32 is 244 bytes, expected 240"):
        raf.open(store_path)


def test_open_rejects_missing_payload(store_path):
    os.unlink(store_path / "t000000_v000" / "depth_moment.f32")
    with pytest.raises(raf.RafError, match=r"depth_moment\.f32, which does not exist"):
        raf.open(store_path)


def test_open_rejects_shape_mismatch(store_path):
    _edit_meta(store_path, lambda m: m["arrays"]["attenuation"].update(shape=[4, 5, 4]))
    with pytest.raises(raf.RafError, match=r"arrays\.attenuation\.shape is \[4, 5, 4\], expected \[4, 5, 3\]"):
        raf.open(store_path)


@pytest.mark.parametrize("change, message", [
    (lambda m: m.pop("bins"), "missing required key 'bins'"),
    (lambda m: m.update(bins=0), "'bins' must be an integer in 1..256"),
    (lambda m: m.update(range=[1.0, 1.0]), "'range' must be \\[s0, s1\\] with finite s0 < s1"),
    (lambda m: m.update(size=[5]), "'size' must be \\[W, H\\]"),
    (lambda m: m.update(row_order="bottom_to_top"), "'row_order' must be 'top_to_bottom'"),
    (lambda m: m["arrays"]["attenuation"].update(dtype="<f8"), "dtype must be '<f4'"),
    (lambda m: m["arrays"]["attenuation"].update(file="../x.f32"), "relative path inside"),
    (lambda m: m.update(channels=["nonsense"]), "'channels' must be a list"),
    (lambda m: m["ground_truth"].pop("background"), "ground_truth: missing required key"),
])
def test_open_rejects_bad_meta(store_path, change, message):
    meta_path = _edit_meta(store_path, change)
    with pytest.raises(raf.RafError, match=message) as info:
        raf.open(store_path)
    assert str(meta_path) in str(info.value)


def test_open_rejects_malformed_json(store_path):
    (store_path / "raf.json").write_text("{ not json")
    with pytest.raises(raf.RafError, match=r"raf\.json: not valid JSON"):
        raf.open(store_path)


def test_open_rejects_index_meta_disagreement(store_path):
    _edit_index(store_path, lambda d: d["entries"][0].update(view=5))
    with pytest.raises(raf.RafError, match="lists time step 0, view 5 but .* says time step 0, view 0"):
        raf.open(store_path)


def test_open_rejects_duplicate_index_entries(store_path):
    _edit_index(store_path, lambda d: d["entries"].append(dict(d["entries"][0])))
    with pytest.raises(raf.RafError, match="listed twice"):
        raf.open(store_path)


def test_readers_ignore_unknown_keys(store_path):
    _edit_index(store_path, lambda d: d.update(future_key=1))
    _edit_meta(store_path, lambda m: m.update(another_future_key={"a": 1}))
    assert raf.open(store_path).bins == 3


# --- stores of several entries ---------------------------------------------------------------

def test_multi_entry_listing_order(series_path):
    store = raf.open(series_path)
    keys = [(e.time_step, e.view) for e in store.entries]
    assert keys == [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert [(e.time_step, e.view) for e in store] == keys
    assert len(store) == 4
    assert store.time_steps == [0, 1] and store.views == [0, 1]
    index = json.loads((series_path / "raf.json").read_text())
    assert [(r["time_step"], r["view"]) for r in index["entries"]] == keys
    assert [r["path"] for r in index["entries"]] == ["t000000_v000", "t000000_v001",
                                                     "t000001_v000", "t000001_v001"]
    assert [r["time"] for r in index["entries"]] == [0.0, 0.0, 0.1, 0.1]


def test_entry_selection(series_path):
    store = raf.open(series_path)
    e = store.entry(time_step=1, view=0)
    assert (e.time_step, e.view) == (1, 0)
    np.testing.assert_array_equal(e.attenuation,
                                  np.float32(entry_fields(1, 0)["attenuation"]))
    with pytest.raises(raf.RafError, match=r"no entry for time step 5, view 0; available .*\(1, 1\)"):
        store.entry(time_step=5, view=0)
    with pytest.raises(raf.RafError, match="2 entries match time step 1, view any"):
        store.entry(time_step=1)


def test_single_entry_delegation(store_path):
    store = raf.open(store_path)
    e = store.entries[0]
    assert len(store) == 1 and store.single() is e and store.entry() is e
    assert store.attenuation is e.attenuation
    assert store.transmittance is e.transmittance
    assert store.depth_moment is e.depth_moment and store.optical_depth is e.optical_depth
    assert store.meta is e.meta and store.meta["format"] == "raf-entry"
    assert store.index["format"] == "raf-store"
    assert store.bins == 3 and store.range == (0.0, 1.0) and store.size == (5, 4)
    np.testing.assert_array_equal(store.bin_centers, e.bin_centers)
    assert store.ground_truth is e.ground_truth
    assert (store.time_step, store.view, store.time) == (0, 0, 0.0)


def test_multi_entry_store_refuses_delegation(series_path):
    store = raf.open(series_path)
    with pytest.raises(raf.RafError, match="holds 4 entries .*store.entry"):
        store.attenuation
    with pytest.raises(raf.RafError, match="holds 4 entries"):
        store.meta


# --- writer validation: nothing is written on bad input -------------------------------------

@pytest.mark.parametrize("change, message", [
    (lambda f: f.update(transmittance=np.ones((4, 6))), r"'transmittance' must have shape \(4, 5\)"),
    (lambda f: f.update(attenuation=np.ones((4, 5))), "'attenuation' must have 3 dimensions"),
    (lambda f: f.update(attenuation=np.ones((2, 2, 257)), transmittance=np.ones((2, 2)),
                        depth_moment=None, optical_depth=None), "at most 256"),
    (lambda f: f.update(depth_moment=np.ones((4, 5, 2))), r"'depth_moment' must have shape \(4, 5, 3\)"),
    (lambda f: f.update(attenuation=f["attenuation"].astype(complex)), "real numbers"),
    (lambda f: f["attenuation"].__setitem__((1, 1, 1), np.nan), "'attenuation' holds NaN"),
    (lambda f: f["transmittance"].__setitem__((3, 0), np.inf), "'transmittance' holds NaN, infinity"),
    (lambda f: f["optical_depth"].__setitem__((0, 0, 0), np.nan), "'optical_depth' holds NaN or -inf"),
    (lambda f: f["attenuation"].__setitem__((0, 0, 0), 1e300), "beyond float32"),
    (lambda f: f.update(time=float("nan")), "'time' must be a finite number"),
    (lambda f: f.update(time_step=-1), "'time_step' must be an integer >= 0"),
    (lambda f: f.update(view=1.5), "'view' must be an integer"),
    (lambda f: f["meta"].pop("range"), "missing required key 'range'"),
    (lambda f: f["meta"].update(range=[0.0, float("nan")]), "range\\[1\\] is NaN or infinite"),
    (lambda f: f["meta"].update(range=[2.0, 1.0]), "with finite s0 < s1"),
    (lambda f: f["meta"]["camera"].update(view_up=[0, 1]), "camera.view_up' must be 3 finite numbers"),
    (lambda f: f["meta"]["camera"].pop("parallel_scale"), "camera: missing required key 'parallel_scale'"),
    (lambda f: f["meta"].update(sample_distance=0), "'sample_distance' must be a finite number > 0"),
    (lambda f: f["meta"].update(opacity=[[1.0, 0.1], [0.0, 0.2]]), "'opacity' is not sorted"),
    (lambda f: f["meta"].update(component="x"), "'component' must be an integer >= 0 or"),
    (lambda f: f["meta"].update(range_mode="sometimes"), "'range_mode' must be one of"),
    (lambda f: f["meta"].update(bins=4), "'bins' is 4, but the writer derives 3"),
    (lambda f: f["meta"].update(extra=object()), "cannot be written as JSON"),
    (lambda f: f.update(meta=[1, 2]), "meta must be a dict"),
    (lambda f: f.update(ground_truth={"rgb": np.zeros((4, 5, 3))}), "ground_truth: missing 'transmittance'"),
    (lambda f: f.update(colour=1), "unexpected keyword argument 'colour'"),
])
def test_writer_validates_before_writing(tmp_path, change, message):
    fields = entry_fields(ground_truth=False)
    change(fields)
    with pytest.raises(raf.RafError, match=message):
        raf.write_store(tmp_path / "s.raf", [fields])
    assert listing(tmp_path) == []
    with pytest.raises(raf.RafError, match=message):
        raf.append_entry(tmp_path / "s.raf", fields)
    assert listing(tmp_path) == []


def test_camera_checks_follow_the_projection(tmp_path):
    fields = entry_fields()
    fields["meta"]["camera"]["parallel_scale"] = 0.0  # unused by a perspective camera
    raf.write_store(tmp_path / "a.raf", [fields])
    fields["meta"]["camera"]["parallel_projection"] = True
    with pytest.raises(raf.RafError, match="'camera.parallel_scale' must be a finite number > 0"):
        raf.write_store(tmp_path / "b.raf", [fields])
    fields["meta"]["camera"].update(parallel_scale=2.0, view_angle=0.0)  # unused when parallel
    raf.write_store(tmp_path / "c.raf", [fields])
    fields["meta"]["camera"]["parallel_projection"] = False
    with pytest.raises(raf.RafError, match="'camera.view_angle' must be a number of degrees"):
        raf.write_store(tmp_path / "d.raf", [fields])


def test_derived_meta_keys_may_repeat_the_derived_value(tmp_path):
    fields = entry_fields()
    fields["meta"].update(bins=3, size=[5, 4], row_order="top_to_bottom")
    assert raf.write_store(tmp_path / "s.raf", [fields]).bins == 3


def test_ground_truth_is_validated(tmp_path):
    fields = entry_fields(ground_truth=True)
    fields["ground_truth"]["background"] = [1.0, 2.0, 0.0]
    with pytest.raises(raf.RafError, match="ground_truth: 'background' must be"):
        raf.write_store(tmp_path / "s.raf", [fields])
    fields = entry_fields(ground_truth=True)
    fields["ground_truth"]["rgb"] = np.zeros((4, 4, 3))
    with pytest.raises(raf.RafError, match=r"ground_truth: 'rgb' must have shape \(4, 5, 3\)"):
        raf.write_store(tmp_path / "s.raf", [fields])
    assert listing(tmp_path) == []


# --- atomicity -------------------------------------------------------------------------------

def test_store_writer_exception_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError):
        with raf.StoreWriter(tmp_path / "s.raf") as w:
            w.add(**entry_fields(0, 0))
            assert any(n.startswith(".s.raf.partial-") for n in listing(tmp_path))
            raise RuntimeError("simulated crash of the generator")
    assert listing(tmp_path) == []


def test_store_writer_streams_entries(tmp_path):
    with raf.StoreWriter(tmp_path / "s.raf") as w:
        w.add(**entry_fields(2, 0))
        w.add(raf.EntryData(**entry_fields(1, 0)))
        w.add(entry_fields(1, 1))
        with pytest.raises(raf.RafError, match="time step 1, view 1 was already added"):
            w.add(**entry_fields(1, 1))
        assert not (tmp_path / "s.raf").exists()  # nothing is visible before commit
    assert listing(tmp_path) == ["s.raf"]
    assert [(e.time_step, e.view) for e in raf.open(tmp_path / "s.raf")] == [(1, 0), (1, 1), (2, 0)]


def test_failure_while_writing_a_file_leaves_no_partial_dir(tmp_path, monkeypatch):
    real = raf.writer.entrydir.write_new_file

    def failing(path, data):
        if path.name == "meta.json":
            raise OSError(28, "No space left on device")
        real(path, data)
    monkeypatch.setattr(raf.writer.entrydir, "write_new_file", failing)
    with pytest.raises(raf.RafError, match="No space left on device"):
        raf.write_store(tmp_path / "s.raf", [entry_fields()])
    assert listing(tmp_path) == []


def test_failed_append_leaves_store_unchanged(series_path, monkeypatch):
    before = (series_path / "raf.json").read_bytes()
    names = listing(series_path)

    def failing(path, data):
        raise OSError(5, "Input/output error")
    monkeypatch.setattr(raf.writer.entrydir, "write_new_file", failing)
    with pytest.raises(raf.RafError, match="Input/output error"):
        raf.append_entry(series_path, **entry_fields(7, 0))
    assert (series_path / "raf.json").read_bytes() == before
    assert listing(series_path) == names


def test_failed_index_update_removes_the_new_entry(series_path, monkeypatch):
    before = (series_path / "raf.json").read_bytes()
    names = listing(series_path)

    def failing(path, write):
        raise OSError(5, "Input/output error")
    monkeypatch.setattr(raf.atomic, "write_file", failing)
    with pytest.raises(OSError):
        raf.append_entry(series_path, **entry_fields(7, 0))
    assert (series_path / "raf.json").read_bytes() == before
    assert listing(series_path) == names


def test_refuses_to_overwrite_non_store_paths(tmp_path):
    (tmp_path / "file").write_text("precious")
    (tmp_path / "dir").mkdir()
    (tmp_path / "dir" / "data.txt").write_text("precious")
    (tmp_path / "empty").mkdir()
    for name in ("file", "dir", "empty"):
        for overwrite in (False, True):
            with pytest.raises(raf.RafError, match="exists and is not a RAF store"):
                raf.write_store(tmp_path / name, [entry_fields()], overwrite=overwrite)
        with pytest.raises(raf.RafError, match="not a RAF store"):
            raf.append_entry(tmp_path / name, **entry_fields())
    assert (tmp_path / "file").read_text() == "precious"
    assert listing(tmp_path / "dir") == ["data.txt"] and listing(tmp_path / "empty") == []
    assert listing(tmp_path) == ["dir", "empty", "file"]


def test_existing_store_needs_overwrite(store_path):
    parent = store_path.parent
    with pytest.raises(raf.RafError, match="already exists .*overwrite=True"):
        raf.write_store(store_path, [entry_fields(5, 5)])
    assert [(e.time_step, e.view) for e in raf.open(store_path)] == [(0, 0)]
    new = raf.write_store(store_path, [entry_fields(5, 5, channels=False)], overwrite=True)
    assert [(e.time_step, e.view) for e in new] == [(5, 5)]
    assert listing(store_path) == ["data.csv", "raf.json", "t000005_v005"]
    assert listing(parent) == [store_path.name]  # no .partial or .old directory left


def test_write_store_into_missing_directory(tmp_path):
    with pytest.raises(raf.RafError, match="does not exist"):
        raf.write_store(tmp_path / "no" / "s.raf", [entry_fields()])
    assert listing(tmp_path) == []


# --- appending -------------------------------------------------------------------------------

def test_append_creates_store_and_adds(tmp_path):
    path = tmp_path / "s.raf"
    e = raf.append_entry(path, time_step=3, time=0.3, view=1,
                         attenuation=np.full((2, 2, 1), 0.25), transmittance=np.full((2, 2), 0.75),
                         meta={"range": [-1.0, 1.0]})
    assert isinstance(e, raf.Entry) and (e.time_step, e.view) == (3, 1)
    assert e.path == path / "t000003_v001"
    assert listing(tmp_path) == ["s.raf"]
    assert raf.open(path).single().attenuation.tolist() == [[[0.25], [0.25]], [[0.25], [0.25]]]


def test_append_refuses_duplicates(series_path):
    before = (series_path / "raf.json").read_bytes()
    with pytest.raises(raf.RafError, match="already holds time step 1, view 0"):
        raf.append_entry(series_path, **entry_fields(1, 0))
    assert (series_path / "raf.json").read_bytes() == before


def test_append_replaces_a_leftover_of_an_interrupted_append(series_path):
    leftover = series_path / "t000009_v000"
    leftover.mkdir()
    (leftover / "attenuation.f32").write_bytes(b"half")
    e = raf.append_entry(series_path, **entry_fields(9, 0))
    assert listing(leftover) == ["attenuation.f32", "depth_moment.f32", "meta.json",
                                 "optical_depth.f32", "preview.png", "transmittance.f32"]
    assert e.attenuation.shape == (4, 5, 3) and len(raf.open(series_path)) == 5


def test_append_keeps_unknown_index_keys(series_path):
    _edit_index(series_path, lambda d: d.update(title="my run"))
    raf.append_entry(series_path, **entry_fields(4, 0))
    doc = json.loads((series_path / "raf.json").read_text())
    assert doc["title"] == "my run" and len(doc["entries"]) == 5


def test_append_refuses_a_store_of_unknown_version(series_path):
    _edit_index(series_path, lambda d: d.update(format_version=2))
    names = listing(series_path)
    with pytest.raises(raf.RafError, match="format_version 2 is not supported"):
        raf.append_entry(series_path, **entry_fields(4, 0))
    assert listing(series_path) == names


def test_reader_ignores_unlisted_entry_dirs(series_path):
    """A crash after the entry rename but before the index update leaves an unlisted entry:
    readers follow raf.json and do not see it."""
    shutil.copytree(series_path / "t000000_v000", series_path / "t000008_v000")
    assert len(raf.open(series_path)) == 4
