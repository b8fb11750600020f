#include "rafResultFields.h"

namespace raf
{
OutputFields describeResult(const RafResult& res, const RafRequest& request, double totalSeconds)
{
  OutputFields f;
  f.bins = request.bins;
  f.range = { { res.range[0], res.range[1] } };
  StoreCamera c;
  c.position = { { res.camera.position.x, res.camera.position.y, res.camera.position.z } };
  c.focalPoint = { { res.camera.focalPoint.x, res.camera.focalPoint.y, res.camera.focalPoint.z } };
  c.viewUp = { { res.camera.viewUp.x, res.camera.viewUp.y, res.camera.viewUp.z } };
  c.viewAngle = res.camera.viewAngle;
  c.parallelProjection = res.camera.parallelProjection;
  c.parallelScale = res.camera.parallelScale;
  f.camera = c;
  f.sampling = OutputFields::Sampling{ res.sampling.sampleDistance, res.sampling.unitDistance };
  f.layerBoundaries = res.layerBoundaries;
  if (!request.dvr && request.opticalDepthMoments)
  {
    f.momentOrigin = res.momentOrigin;
  }
  f.opacity = res.opacity;
  f.timings = OutputFields::Timings{ totalSeconds, res.timings.sampling, res.timings.exchange,
    res.timings.compositing, static_cast<double>(res.totalSamples), res.threads };
  f.rows = std::array<int, 2>{ { res.piece.rows.begin, res.piece.rows.end } };
  f.imageSize = std::array<int, 2>{ { request.width, request.height } };
  f.compositing = OutputFields::Compositing{ static_cast<int>(request.strategy),
    static_cast<double>(res.composite.messagesSent), static_cast<double>(res.composite.bytesSent),
    res.exchanged, static_cast<double>(res.exchange.bytesSent) };
  return f;
}
}
