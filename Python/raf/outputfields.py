"""The field data of a RAF image and the one "filter result -> store entry" step in Python.

The RayAttenuation filter attaches to its image, beside the point arrays, the field arrays that
``Library/Store/rafOutputFields.h`` names (``docs/fielddata.md``):
:func:`read_output_fields` reads them by name, :func:`result_meta` turns them into an entry's
metadata as the C++ ``raf::entryMetaOf`` does, and :func:`entry_from_result` adds what the
caller knows (array, component, source, generator, ...) and returns the keyword arguments of
``raf.append_entry`` and ``raf.StoreWriter.add``; ``raf_generate.py`` and the Catalyst pipeline
both write their entries through it. :func:`write_figures` / :func:`read_figures` are the
Catalyst script's hand-over of its per-step figures to the C adaptor (``raf_figures``).
"""

from . import options
from .errors import RafError

#: Field arrays of a RAF image: name -> names of its values, in order ("pairs": any number of
#: (v, a) pairs, "list": any number of values). The same list as rafOutputFields.h.
FIELDS = {
    "raf_bins": ("bins",),
    "raf_range": ("s0", "s1"),
    "raf_camera": ("position_x", "position_y", "position_z", "focal_point_x", "focal_point_y",
                   "focal_point_z", "view_up_x", "view_up_y", "view_up_z", "view_angle",
                   "parallel_projection", "parallel_scale"),
    "raf_sampling": ("sample_distance", "unit_distance"),
    "raf_layer_boundaries": "list",
    "raf_moment_origin": ("moment_origin",),
    "raf_opacity": "pairs",
    "raf_timings": ("total_s", "sampling_s", "exchange_s", "compositing_s"),
    "raf_samples": ("samples",),
    "raf_threads": ("threads",),
    "raf_rows": ("first", "end"),
    "raf_image_size": ("width", "height"),
    "raf_compositing": ("strategy", "messages_sent_rank0", "bytes_sent_rank0",
                        "boundary_exchange", "boundary_bytes_sent_rank0"),
}

#: raf_figures, the Catalyst script's figures of a step for the C adaptor, in order
#: (rafOutputFields.h, PipelineFigures).
FIGURES = ("exchange", "sampling", "compositing", "gather", "write", "total", "bytes", "views")

#: CompositeStrategy by number (the options table lists them in the enumeration's order).
COMPOSITING = tuple(options.KEYS["compositing"]["choices"])


def _values(fd, name):
    a = fd.GetArray(name) if fd is not None else None
    if a is None:
        return None
    return [a.GetValue(i) for i in range(a.GetNumberOfTuples() * a.GetNumberOfComponents())]


def read_output_fields(fd, required=("raf_bins", "raf_range")):
    """The field arrays of a RAF image (a ``vtkFieldData``) by name: a dict of dicts (FIELDS'
    value names), ``raf_opacity`` as a list of [v, a]; absent arrays are left out, ``required``
    ones raise RafError."""
    out = {}
    for name, keys in FIELDS.items():
        v = _values(fd, name)
        if v is None:
            if name in required:
                raise RafError("the filter output has no field data %r" % name)
            continue
        if keys == "pairs":
            out[name] = [[v[i], v[i + 1]] for i in range(0, len(v) - 1, 2)]
        elif keys == "list":
            out[name] = list(v)
        elif len(v) == len(keys):
            out[name] = dict(zip(keys, v))
        elif name in required:
            raise RafError("field data %r has %d values, expected %d" % (name, len(v), len(keys)))
    order = fd.GetAbstractArray("raf_row_order") if fd is not None else None
    out["raf_row_order"] = order.GetValue(0) if order is not None else None
    return out


def result_meta(fields):
    """An entry's metadata from :func:`read_output_fields` (range, camera, sampling, opacity,
    timings, compositing), as ``raf::entryMetaOf`` makes it in C++."""
    meta = {"range": [fields["raf_range"]["s0"], fields["raf_range"]["s1"]]}
    cam = fields.get("raf_camera")
    if cam is not None:
        meta["camera"] = {
            "position": [cam["position_x"], cam["position_y"], cam["position_z"]],
            "focal_point": [cam["focal_point_x"], cam["focal_point_y"], cam["focal_point_z"]],
            "view_up": [cam["view_up_x"], cam["view_up_y"], cam["view_up_z"]],
            "view_angle": cam["view_angle"],
            "parallel_projection": bool(cam["parallel_projection"]),
            "parallel_scale": cam["parallel_scale"]}
    s = fields.get("raf_sampling")
    if s is not None:
        meta["sample_distance"] = s["sample_distance"]
        meta["unit_distance"] = s["unit_distance"]
    if fields.get("raf_moment_origin") is not None:
        meta["moment_origin"] = fields["raf_moment_origin"]["moment_origin"]
    if fields.get("raf_layer_boundaries"):
        meta["layer_boundaries"] = list(fields["raf_layer_boundaries"])
    meta["opacity"] = fields.get("raf_opacity") or []
    t, n, th = fields.get("raf_timings"), fields.get("raf_samples"), fields.get("raf_threads")
    if t is not None and n is not None and th is not None:
        samples, threads = n["samples"], int(th["threads"])
        meta["timings"] = {
            "total_s": t["total_s"], "sampling_s": t["sampling_s"], "samples": int(samples),
            "threads": threads,
            "samples_per_second_per_thread": (samples / t["sampling_s"] / threads
                                              if t["sampling_s"] > 0 and threads > 0 else 0.0),
            "exchange_s": t["exchange_s"], "compositing_s": t["compositing_s"]}
    c = fields.get("raf_compositing")
    if c is not None:
        meta["compositing"] = {
            "strategy": COMPOSITING[int(c["strategy"])],
            "messages_sent_rank0": int(c["messages_sent_rank0"]),
            "bytes_sent_rank0": int(c["bytes_sent_rank0"]),
            "boundary_exchange": bool(c["boundary_exchange"]),
            "boundary_bytes_sent_rank0": int(c["boundary_bytes_sent_rank0"])}
    return meta


def entry_from_result(result, *, time_step, time, view, array, component_index, custom_range,
                      source, generator, processes, generate_s, encoding, encoding_params=None,
                      ground_truth=None, insitu=None):
    """The filter result -> store entry step: ``result`` as ``raf.pvsupport.fetch_result``
    returns it (arrays and "meta"), with what the caller knows, as the keyword arguments of
    ``raf.append_entry`` / ``raf.StoreWriter.add``. ``result`` is left as it was."""
    meta = {k: v for k, v in result["meta"].items() if k not in ("size", "bins")}
    meta["timings"] = dict(meta["timings"], generate_s=generate_s)
    meta["compositing"] = dict(meta["compositing"], processes=processes)
    meta.update(array=array, component="magnitude" if component_index < 0 else component_index,
                range_mode="custom" if custom_range else "auto", source=source,
                generator=generator)
    if insitu is not None:
        meta["insitu"] = insitu
    entry = dict(time_step=int(time_step), time=float(time), view=int(view),
                 attenuation=result["attenuation"], transmittance=result["transmittance"],
                 depth_moment=result.get("depth_moment"),
                 optical_depth=result.get("optical_depth"),
                 optical_depth_moment1=result.get("optical_depth_moment1"),
                 optical_depth_moment2=result.get("optical_depth_moment2"), meta=meta,
                 encoding=encoding, encoding_params=encoding_params or None)
    if ground_truth is not None:
        entry["ground_truth"] = ground_truth
    if result.get("layers"):
        # The entry's own arrays stay the filter's RAF of the whole ray, which the layers
        # compose to (docs/format.md, "Depth layers").
        entry.update(layers=result["layers"], layer_boundaries=meta.pop("layer_boundaries"))
    return entry


def write_figures(fd, figures, error):
    """raf_figures (FIGURES, from the dict ``figures``; missing keys 0) and raf_error into the
    data description's user data ``fd``."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkStringArray
    a = vtkDoubleArray()
    a.SetName("raf_figures")
    for key in FIGURES:
        a.InsertNextValue(float(figures.get(key, 0.0)))
    fd.RemoveArray("raf_figures")
    fd.AddArray(a)
    s = vtkStringArray()
    s.SetName("raf_error")
    s.InsertNextValue(error or "")
    fd.RemoveArray("raf_error")
    fd.AddArray(s)


def read_figures(fd):
    """raf_figures as a dict (None when absent)."""
    v = _values(fd, "raf_figures")
    return dict(zip(FIGURES, v)) if v is not None and len(v) >= len(FIGURES) else None
