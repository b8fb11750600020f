"""Part 1 of the peer benchmark: RAF construction and the project's DVR against ParaView/VTK's
CPU volume rendering of the same view (pvbatch, under xvfb-run).

    xvfb-run -a pvbatch Benchmarks/peers/render_bench.py --threads 1 -o out.json
        [--volumes 128,256,512] [--images 512,1024] [--repeat 2] [--images-dir DIR]
        [--big-image-max-volume 256]

Images above 512^2 are rendered only for volumes up to --big-image-max-volume (default 256:
512^3 at 1024^2 would take several minutes per run on this machine). One process per thread count (run_all.py starts it once for 1 and once for 2 threads, with
LP_NUM_THREADS set to the same count for Mesa's llvmpipe). For each volume (Marschner-Lobb,
float32, on [-1, 1]^3) and image size it times, after a warm-up, best of --repeat:

- ``raf16`` / ``raf64``: the RayAttenuation filter (16 / 64 bins); ``sampling_s`` is the ray
  marching, ``total_s`` the filter's whole RequestData (range, checks, output arrays);
- ``dvr``: the same filter in "Ground-truth DVR" mode (colour + T through the same sampler);
- ``vtk_fixedpoint``: vtkFixedPointVolumeRayCastMapper, sample distance locked to the filter's,
  image sample distance 1, no automatic adjustment, trilinear interpolation, no shading;
- ``vtk_smart_raycast``: vtkSmartVolumeMapper with RequestedRenderMode RayCast (VTK builds a
  fixed-point ray caster inside it);
- ``vtk_smart_default``: vtkSmartVolumeMapper in its default mode, which on this headless
  machine picks the GPU ray caster running on Mesa llvmpipe (a multi-threaded CPU rasteriser):
  what ParaView's "Volume" representation does in pvbatch without a GPU.

Every VTK time is one vtkRenderWindow.Render() (ray casting plus drawing the image) after a
warm-up Render() of the same mapper, with the
camera, image size, sample distance, opacity function and unit distance the filter used, read
back from the filter's output. The project's DVR image and VTK's images of the smallest
configuration are written as PNGs and their mean absolute difference (8-bit) is reported, so
that "the same view" is checked, not assumed. The filter is warmed up once per process, bin
count and image size (it keeps nothing between runs; the warm-up covers set-up and first touch).
"""
import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "Python"))

import numpy as np  # noqa: E402

import raf_make_volume  # noqa: E402
from raf import pvsupport  # noqa: E402

OPACITY = [[0.0, 0.0], [0.35, 0.0], [0.55, 0.25], [0.75, 0.6], [1.0, 0.9]]
# Colour for the DVR runs (x, r, g, b), the same function for the project and for VTK.
COLORS = [[0.0, 0.23, 0.30, 0.75], [0.5, 0.87, 0.87, 0.87], [1.0, 0.71, 0.02, 0.15]]
UNIT_DISTANCE = 0.05


def make_volume(n):
    """raf_make_volume.make("marschner-lobb", n), computed slab by slab (512^3 in < 1 GB)."""
    c = np.linspace(-1.0, 1.0, n)
    y, x = np.meshgrid(c, c, indexing="ij")
    out = np.empty((n, n, n), dtype=np.float32)
    for k in range(n):
        out[k] = raf_make_volume.marschner_lobb(x, y, np.full_like(x, c[k]))
    return out


def vtk_image(values, n):
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    img = vtkImageData()
    img.SetDimensions(n, n, n)
    img.SetOrigin(-1, -1, -1)
    h = 2.0 / (n - 1)
    img.SetSpacing(h, h, h)
    arr = numpy_to_vtk(values.ravel(), deep=True)
    arr.SetName("f")
    img.GetPointData().SetScalars(arr)
    return img


def time_filter(f, settings, repeat, dvr=False, warm_up=True):
    """Best of `repeat` runs, after one warm-up run when `warm_up`; each run nudges the azimuth
    by 1e-6 degrees so that the filter re-executes. (The filter caches nothing between runs, so
    only the first run of a proxy - plugin and pipeline set-up, first touch of the volume - needs
    a warm-up.)"""
    best = None
    out = None
    first = 0 if warm_up else 1
    for i in range(first, repeat + 1):
        settings.azimuth = 30 + 1e-6 * i
        pvsupport.configure(f, settings)
        if dvr:
            f.OutputMode = 1
        out = pvsupport.fetch_result(f)
        t = out["meta"]["timings"]
        if i and (best is None or t["sampling_s"] < best["sampling_s"]):
            best = dict(t)
    return best, out


class VtkScene:
    """One render window with a volume whose mapper can be swapped."""

    def __init__(self, image, size, meta, threads):
        from vtkmodules.vtkCommonCore import vtkMultiThreader
        from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderer,
                                                 vtkRenderWindow, vtkVolume, vtkVolumeProperty)
        from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
        import vtkmodules.vtkRenderingOpenGL2  # noqa: F401
        import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401

        vtkMultiThreader.SetGlobalMaximumNumberOfThreads(threads)
        self.threads = threads
        self.image = image
        self.window = vtkRenderWindow()
        self.window.SetOffScreenRendering(1)
        self.window.SetSize(size, size)
        self.window.SetMultiSamples(0)
        self.renderer = vtkRenderer()
        self.renderer.SetBackground(0, 0, 0)
        self.window.AddRenderer(self.renderer)
        otf = vtkPiecewiseFunction()
        for x, a in meta["opacity"]:
            otf.AddPoint(x, a)
        ctf = vtkColorTransferFunction()
        for x, r, g, b in COLORS:
            ctf.AddRGBPoint(x, r, g, b)
        prop = vtkVolumeProperty()
        prop.SetScalarOpacity(otf)
        prop.SetColor(ctf)
        prop.SetInterpolationTypeToLinear()
        prop.ShadeOff()
        prop.SetScalarOpacityUnitDistance(meta["unit_distance"])
        self.volume = vtkVolume()
        self.volume.SetProperty(prop)
        self.renderer.AddVolume(self.volume)
        cam = self.renderer.GetActiveCamera()
        c = meta["camera"]
        cam.SetPosition(*c["position"])
        cam.SetFocalPoint(*c["focal_point"])
        cam.SetViewUp(*c["view_up"])
        cam.SetViewAngle(c["view_angle"])
        self.renderer.ResetCameraClippingRange()
        self.dt = meta["sample_distance"]

    def mapper(self, kind):
        from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
        from vtkmodules.vtkRenderingVolumeOpenGL2 import vtkSmartVolumeMapper
        if kind == "vtk_fixedpoint":
            m = vtkFixedPointVolumeRayCastMapper()
            m.SetNumberOfThreads(self.threads)
            m.SetLockSampleDistanceToInputSpacing(0)
            m.SetImageSampleDistance(1.0)
            m.SetMinimumImageSampleDistance(1.0)
            m.SetMaximumImageSampleDistance(1.0)
        else:
            m = vtkSmartVolumeMapper()
            if kind == "vtk_smart_raycast":
                m.SetRequestedRenderModeToRayCast()
            m.InteractiveAdjustSampleDistancesOff()
        m.AutoAdjustSampleDistancesOff()
        m.SetSampleDistance(self.dt)
        m.SetInputData(self.image)
        return m

    def time(self, kind, repeat):
        m = self.mapper(kind)
        self.volume.SetMapper(m)
        self.renderer.ResetCameraClippingRange()
        self.window.Render()  # warm-up: uploads / converts the volume, builds space-leaping data
        best = None
        for _ in range(repeat):
            t0 = time.perf_counter()
            self.window.Render()
            t = time.perf_counter() - t0
            best = t if best is None else min(best, t)
        mode = None
        if kind.startswith("vtk_smart"):
            mode = {0: "default", 1: "ray cast (fixed point)", 2: "GPU ray cast", 3: "OSPRay",
                    4: "undefined", 5: "invalid"}.get(m.GetLastUsedRenderMode(),
                                                       str(m.GetLastUsedRenderMode()))
        return best, mode

    def snapshot(self):
        from vtkmodules.util.numpy_support import vtk_to_numpy
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter
        w2i = vtkWindowToImageFilter()
        w2i.SetInput(self.window)
        w2i.SetInputBufferTypeToRGB()
        w2i.ReadFrontBufferOff()
        w2i.Update()
        out = w2i.GetOutput()
        wd, ht, _ = out.GetDimensions()
        a = vtk_to_numpy(out.GetPointData().GetScalars()).reshape(ht, wd, -1)[::-1, :, :3]
        return np.ascontiguousarray(a)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--volumes", default="128,256,512")
    p.add_argument("--images", default="512,1024")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--skip", default="", help="comma list of method names to skip")
    p.add_argument("--big-image-max-volume", type=int, default=256,
                   help="images above 512^2 only for volumes up to this size (0: no limit); "
                        "keeps the whole benchmark within its time budget on 2 cores")
    p.add_argument("--images-dir", default=None, help="write the cross-check PNGs here")
    p.add_argument("-o", "--output", required=True)
    a = p.parse_args()

    from paraview import simple
    import raf

    pvsupport.load_plugin()
    skip = set(x for x in a.skip.split(",") if x)
    runs = []
    crosscheck = None
    warmed = set()  # (bins or "dvr", image size) already warmed up in this process
    for n in [int(v) for v in a.volumes.split(",")]:
        values = make_volume(n)
        image = vtk_image(values, n)
        src = simple.PVTrivialProducer()
        src.GetClientSideObject().SetOutput(image)
        f = pvsupport.new_filter(src)
        g = pvsupport.new_filter(src)
        g.ColorFunction = pvsupport.color_proxy(COLORS)
        for size in [int(v) for v in a.images.split(",")]:
            if size > 512 and a.big_image_max_volume and n > a.big_image_max_volume:
                continue
            row = {"volume": n, "image": size, "threads": a.threads}
            meta = None
            for bins in (16, 64):
                name = "raf%d" % bins
                if name in skip:
                    continue
                s = pvsupport.FilterSettings(array="f", bins=bins, size=(size, size), azimuth=30,
                                             elevation=25, opacity_nodes=OPACITY,
                                             unit_distance=UNIT_DISTANCE, threads=a.threads)
                t, out = time_filter(f, s, a.repeat, warm_up=(bins, size) not in warmed)
                warmed.add((bins, size))
                row[name] = {"sampling_s": t["sampling_s"], "total_s": t["total_s"],
                             "samples": t["samples"], "threads_used": t["threads"]}
                meta = out["meta"]
                del out
            s = pvsupport.FilterSettings(array="f", bins=16, size=(size, size), azimuth=30,
                                         elevation=25, opacity_nodes=OPACITY,
                                         unit_distance=UNIT_DISTANCE, threads=a.threads)
            t, out = time_filter(g, s, a.repeat, dvr=True, warm_up=("dvr", size) not in warmed)
            warmed.add(("dvr", size))
            row["dvr"] = {"sampling_s": t["sampling_s"], "total_s": t["total_s"],
                          "samples": t["samples"], "threads_used": t["threads"]}
            meta = out["meta"]
            dvr_rgb = np.clip(out["rgb"], 0, 1)  # black background: I = rgb
            del out
            row["camera"] = meta["camera"]
            row["sample_distance"] = meta["sample_distance"]
            scene = VtkScene(image, size, meta, a.threads)
            for kind in ("vtk_fixedpoint", "vtk_smart_raycast", "vtk_smart_default"):
                if kind in skip:
                    continue
                best, mode = scene.time(kind, a.repeat)
                row[kind] = {"render_s": best}
                if mode:
                    row[kind]["mode"] = mode
                if crosscheck is None or (crosscheck.get("volume") == n
                                          and crosscheck.get("image") == size):
                    shot = scene.snapshot()
                    mine = np.round(dvr_rgb * 255).astype(np.int16)
                    diff = np.abs(mine - shot.astype(np.int16))
                    crosscheck = crosscheck or {"volume": n, "image": size, "mean_abs_diff_8bit": {},
                                                "max_abs_diff_8bit": {}}
                    crosscheck["mean_abs_diff_8bit"][kind] = float(diff.mean())
                    crosscheck["max_abs_diff_8bit"][kind] = int(diff.max())
                    if a.images_dir:
                        os.makedirs(a.images_dir, exist_ok=True)
                        raf.write_png(os.path.join(a.images_dir, "view_%s.png" % kind),
                                      shot.astype(np.float64) / 255.0)
                        raf.write_png(os.path.join(a.images_dir, "view_raf_dvr.png"), dvr_rgb)
                scene.volume.SetMapper(None)
            del scene
            runs.append(row)
            print(json.dumps({k: v for k, v in row.items() if k != "camera"}), flush=True)
        simple.Delete(f)
        simple.Delete(g)
        simple.Delete(src)
        del image, values
    doc = {"threads": a.threads, "repeat": a.repeat, "opacity": OPACITY, "colors": COLORS,
           "unit_distance": UNIT_DISTANCE, "crosscheck": crosscheck, "runs": runs}
    tmp = a.output + ".partial"
    with open(tmp, "w") as fh:
        json.dump(doc, fh, indent=1)
    os.replace(tmp, a.output)


main()
