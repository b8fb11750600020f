"""One volume in pvbatch: its RAF and its ground-truth DVR through the same sampler.

``figures.py`` needs one RAF and dozens of ground-truth images per volume (every opacity
modulation of Figure 5(a) is a new DVR); running them in one process through
:mod:`raf.pvsupport` (the filter ``raf_generate.py`` drives) avoids a pvbatch start per image.
The DVR is the filter's "Ground-truth DVR" mode with the RAF's bin range, so bins, samples and
the opacity-modulation rule (contract section 9) are the RAF's.
"""

import numpy as np

from raf import pvsupport


_LOADED = []


def _load_plugin_once():
    """Load the plugin on the first scene only (ParaView logs an error on a second load)."""
    if not _LOADED:
        _LOADED.append(pvsupport.load_plugin())


class Scene:
    """A :class:`datasets.Dataset` loaded into a trivial producer with two filters on it."""

    def __init__(self, ds, size=(256, 256), bins=None):
        from paraview import simple
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonDataModel import vtkImageData

        _load_plugin_once()
        self.ds = ds
        values = ds.load()
        img = vtkImageData()
        img.SetDimensions(*ds.dims)
        img.SetSpacing(*ds.spacing)
        img.SetOrigin(0.0, 0.0, 0.0)
        arr = numpy_to_vtk(values.ravel(), deep=True)
        arr.SetName("values")
        img.GetPointData().SetScalars(arr)
        self.image = img
        self.values = values
        self.producer = simple.PVTrivialProducer()
        self.producer.GetClientSideObject().SetOutput(img)
        self.settings = pvsupport.FilterSettings(
            array="values", bins=bins or ds.bins, size=tuple(size), opacity_nodes=ds.opacity,
            channels=("depth_moment", "optical_depth"), **ds.view)
        self._raf = pvsupport.new_filter(self.producer)
        #: The plugin computes the optical-depth moments (filter property
        #: ComputeOpticalDepthMoments); the RAFs then carry them.
        self.has_moments = "ComputeOpticalDepthMoments" in self._raf.ListProperties()
        if self.has_moments:
            self.settings.channels += ("optical_depth_moments",)
        self._dvr = pvsupport.new_filter(self.producer)
        self._dvr.OutputMode = 1
        self.rendered = 0

    def raf(self):
        """The RAF: dict with ``attenuation``, ``transmittance``, ``depth_moment``,
        ``optical_depth`` (float32, row 0 at the top) and ``meta``."""
        pvsupport.configure(self._raf, self.settings)
        out = pvsupport.fetch_result(self._raf)
        self.meta = out["meta"]
        self.rendered += 1
        return out

    def dvr(self, opacity_scale=None, per_bin=True, colors=None, opacity=None):
        """Ground-truth DVR premultiplied ``(rgb, T)`` over the RAF's range (call :meth:`raf`
        first): colours ``colors`` (default the dataset's), opacity ``opacity`` (default the
        RAF's), per-bin opacity factors ``opacity_scale`` (None = 1), colours of the sample's
        bin centre when ``per_bin``."""
        s = pvsupport.FilterSettings(**{**self.settings.__dict__, "channels": ()})
        s.opacity_nodes = list(opacity or self.ds.opacity)
        s.bin_opacity_scale = None if opacity_scale is None else [float(v) for v in
                                                                  np.ravel(opacity_scale)]
        s.scalar_range = tuple(self.meta["range"])
        pvsupport.configure(self._dvr, s)
        self._dvr.ColorFunction = pvsupport.color_proxy(colors or self.ds.colors)
        self._dvr.PerBinColors = 1 if per_bin else 0
        out = pvsupport.fetch_result(self._dvr)
        self.rendered += 1
        return out["rgb"].astype(np.float64), out["transmittance"].astype(np.float64)
