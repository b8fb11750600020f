"""The ground truth of an entry to write: validated DVR arrays, transfer function and PNG."""

import math
import os

from .. import layout
from ..errors import RafError
from ..image import to_rgb8, to_uint8
from ..jsonio import to_plain
from ..png import encode_png, read_png
from ..reconstruction import composite
from .payloads import check_values, field, payload


class GroundTruthData:
    """The validated ground truth of an entry to write (see :class:`EntryData`)."""

    _REQUIRED = ("rgb", "transmittance", "color", "opacity", "background")

    def __init__(self, spec, width, height, where):
        where = "%s: ground_truth" % where
        missing = [k for k in self._REQUIRED if field(spec, k) is None]
        if missing:
            raise RafError("%s: missing %s" % (where, ", ".join(map(repr, missing))))
        self.rgb = payload(field(spec, "rgb"), "rgb", where, (height, width, 3))
        self.transmittance = payload(field(spec, "transmittance"), "transmittance", where,
                                      (height, width))
        check_values(self.rgb, "rgb", where)
        check_values(self.transmittance, "transmittance", where)
        plain = {k: to_plain(field(spec, k), "%s: %r" % (where, k))
                 for k in ("color", "opacity", "background")}
        self.color = layout.check_point_list(plain["color"], ("v", "r", "g", "b"), "color", where)
        self.opacity = layout.check_point_list(plain["opacity"], ("v", "a"), "opacity", where)
        self.background = list(layout.check_color(plain["background"], "background", where))
        # Optional opacity modulation the DVR was rendered with (one factor per bin, >= 0).
        scale = field(spec, "opacity_scale")
        self.opacity_scale = None
        if scale is not None:
            scale = [float(x) for x in to_plain(scale, where)]
            if not all(math.isfinite(x) and x >= 0 for x in scale):
                raise RafError("%s: 'opacity_scale' factors must be finite and >= 0" % where)
            self.opacity_scale = scale
        png = field(spec, "png", True)
        if png is True:
            image = to_uint8(composite(self.rgb, self.transmittance, self.background))
        elif png is False or png is None:
            image = None
        else:
            if isinstance(png, (str, os.PathLike)):
                png = read_png(png)
            image = to_rgb8(png, "%s: png" % where)
            if image.shape != (height, width, 3):
                raise RafError("%s: 'png' image must be %dx%d, got %dx%d"
                               % (where, width, height, image.shape[1], image.shape[0]))
        self.png = None if image is None else encode_png(image)

    def record(self):
        """The ``ground_truth`` object of ``meta.json``."""
        arrays = {name: {"file": layout.GROUND_TRUTH_FILES[name], "dtype": layout.DTYPE,
                         "shape": list(getattr(self, name).shape)}
                  for name in layout.GROUND_TRUTH_FILES}
        doc = {"arrays": arrays}
        if self.png is not None:
            doc["png"] = layout.GROUND_TRUTH_PNG
        doc.update(color=self.color, opacity=self.opacity, background=self.background)
        if self.opacity_scale is not None:
            doc["opacity_scale"] = self.opacity_scale
        return doc
