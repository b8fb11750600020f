"""ParaView state files (.pvsm) as inputs of raf_generate: the volume and camera they hold.

A state file is the XML of a ParaView session (*File > Save State*). What a RAF needs from it is
the volume a reader opened (its ``FileName``), the array the view colours it by, and the camera
of the render view showing it. Everything else in the state (filters, colour maps, other views)
is left alone: the transfer functions stay ``raf_generate``'s options. Plain Python (no
ParaView): the file is read as XML.
"""

import os
import xml.etree.ElementTree as ET

from .errors import RafError

#: The camera properties of a render view (and of a .pvcc camera file).
CAMERA_PROPERTIES = ("CameraPosition", "CameraFocalPoint", "CameraViewUp", "CameraViewAngle",
                     "CameraParallelScale", "CameraParallelProjection")


def _elements(prop):
    return [e.get("value") for e in prop.findall("Element")]


def _proxy_refs(prop):
    return [p.get("value") for p in prop.findall("Proxy")]


def camera_of(props, where, missing="no camera"):
    """The conventions' camera dictionary from a view's (or a .pvcc's) camera properties, a
    dict name -> list of strings (or numbers); RafError naming ``where`` when one is missing
    (``missing`` says what that makes the input) or not a number."""
    values = {}
    for name in CAMERA_PROPERTIES:
        if name in props:
            try:
                values[name] = [float(v) for v in props[name]]
            except (TypeError, ValueError):
                raise RafError("%s: property %s holds a value that is not a number"
                               % (where, name)) from None
    absent = [n for n in CAMERA_PROPERTIES[:3] if len(values.get(n, [])) != 3]
    if absent:
        raise RafError("%s: %s (missing %s)" % (where, missing, ", ".join(absent)))
    cam = {"position": values["CameraPosition"], "focal_point": values["CameraFocalPoint"],
           "view_up": values["CameraViewUp"]}
    if values.get("CameraViewAngle"):
        cam["view_angle"] = values["CameraViewAngle"][0]
    if values.get("CameraParallelScale"):
        cam["parallel_scale"] = values["CameraParallelScale"][0]
    if values.get("CameraParallelProjection"):
        cam["parallel_projection"] = bool(values["CameraParallelProjection"][0])
    return cam


class _Proxy:
    def __init__(self, element):
        self.group = element.get("group")
        self.type = element.get("type")
        self.id = element.get("id")
        self.values = {}
        self.refs = {}
        for prop in element.findall("Property"):
            self.values[prop.get("name")] = _elements(prop)
            self.refs[prop.get("name")] = _proxy_refs(prop)

    def first(self, name, default=None):
        v = self.values.get(name) or []
        return v[0] if v else default


def read_state(path):
    """(volume file, array name or None, camera dictionary) of a ParaView state file.

    The volume is the one file a reader of the state opened; with several, the one a render view
    shows as a volume (Representation "Volume", visible). Raises RafError with a one-line message
    when the file is not a state, holds no reader, several candidates, or a missing file."""
    where = "state file %s" % path
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise RafError("%s: cannot read it as a ParaView state: %s" % (where, exc)) from None
    sms = root if root.tag == "ServerManagerState" else root.find(".//ServerManagerState")
    if sms is None:
        raise RafError("%s: not a ParaView state (no ServerManagerState element)" % where)
    proxies = [_Proxy(e) for e in sms.findall("Proxy")]
    names = {}
    for coll in sms.findall("ProxyCollection"):
        if coll.get("name") == "sources":
            for item in coll.findall("Item"):
                names[item.get("id")] = item.get("name")
    readers = [p for p in proxies if p.group == "sources" and
               any(v for v in (p.values.get("FileName") or p.values.get("FileNames") or []))]
    if not readers:
        raise RafError("%s holds no reader of a file: open the volume in ParaView before "
                       "saving the state" % where)
    reps = [p for p in proxies if p.group == "representations"]

    def shown(reader, volume_only):
        out = []
        for r in reps:
            if reader.id in r.refs.get("Input", []) and r.first("Visibility", "1") == "1":
                if not volume_only or r.first("Representation") == "Volume":
                    out.append(r)
        return out

    chosen = readers
    if len(readers) > 1:
        chosen = [r for r in readers if shown(r, True)]
    if len(chosen) != 1:
        listed = ", ".join(names.get(r.id, r.type) for r in (chosen or readers))
        raise RafError("%s holds %d readers (%s) and %s: give the volume file itself with "
                       "--camera for the view" % (where, len(readers), listed,
                                                   "several are shown as volumes" if chosen
                                                   else "none is shown as a volume"))
    reader = chosen[0]
    files = [f for f in (reader.values.get("FileName") or reader.values.get("FileNames")) if f]
    volume = files[0]
    if not os.path.isabs(volume) or not os.path.exists(volume):
        beside = os.path.join(os.path.dirname(os.path.abspath(path)), os.path.basename(volume))
        if os.path.exists(beside):
            volume = beside
        elif not os.path.exists(volume):
            raise RafError("%s: its volume %s does not exist (nor beside the state file)"
                           % (where, files[0]))
    array = None
    rep_ids = set()
    for r in shown(reader, True) or shown(reader, False):
        rep_ids.add(r.id)
        colour = r.values.get("ColorArrayName") or []
        if array is None and len(colour) >= 5 and colour[4]:
            array = colour[4]
    views = [p for p in proxies if p.group == "views" and "CameraPosition" in p.values]
    showing = [v for v in views if rep_ids & set(v.refs.get("Representations", []))]
    view = (showing or views or [None])[0]
    if view is None:
        raise RafError("%s holds no render view (no camera)" % where)
    return volume, array, camera_of(view.values, where)
