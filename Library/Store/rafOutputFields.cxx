#include "rafOutputFields.h"

#include "rafCompositeSchedule.h"

namespace raf
{
namespace
{
constexpr const char* Bins = "raf_bins";
constexpr const char* Range = "raf_range";
constexpr const char* Camera = "raf_camera";
constexpr const char* Sampling = "raf_sampling";
constexpr const char* Opacity = "raf_opacity";
constexpr const char* LayerBoundaries = "raf_layer_boundaries";
constexpr const char* MomentOrigin = "raf_moment_origin";
constexpr const char* Timings = "raf_timings";
constexpr const char* Samples = "raf_samples";
constexpr const char* Threads = "raf_threads";
constexpr const char* Rows = "raf_rows";
constexpr const char* ImageSize = "raf_image_size";
constexpr const char* Compositing = "raf_compositing";
}

std::vector<FieldArray> packOutputFields(const OutputFields& f)
{
  std::vector<FieldArray> out;
  out.push_back({ Bins, 1, { static_cast<double>(f.bins) } });
  out.push_back({ Range, 1, { f.range[0], f.range[1] } });
  if (f.camera)
  {
    const StoreCamera& c = *f.camera;
    out.push_back({ Camera, 1,
      { c.position[0], c.position[1], c.position[2], c.focalPoint[0], c.focalPoint[1],
        c.focalPoint[2], c.viewUp[0], c.viewUp[1], c.viewUp[2], c.viewAngle,
        c.parallelProjection ? 1.0 : 0.0, c.parallelScale } });
  }
  if (f.sampling)
  {
    out.push_back({ Sampling, 1, { f.sampling->sampleDistance, f.sampling->unitDistance } });
  }
  if (!f.layerBoundaries.empty())
  {
    out.push_back({ LayerBoundaries, 1, f.layerBoundaries });
  }
  if (f.momentOrigin)
  {
    out.push_back({ MomentOrigin, 1, { *f.momentOrigin } });
  }
  if (f.timings)
  {
    const auto& t = *f.timings;
    out.push_back({ Samples, 1, { t.samples } });
    out.push_back({ Timings, 1, { t.total, t.sampling, t.exchange, t.compositing } });
    out.push_back({ Threads, 1, { static_cast<double>(t.threads) } });
  }
  if (f.rows)
  {
    out.push_back({ Rows, 1, { static_cast<double>((*f.rows)[0]), static_cast<double>((*f.rows)[1]) } });
  }
  if (f.imageSize)
  {
    out.push_back({ ImageSize, 1,
      { static_cast<double>((*f.imageSize)[0]), static_cast<double>((*f.imageSize)[1]) } });
  }
  if (f.compositing)
  {
    const auto& c = *f.compositing;
    out.push_back({ Compositing, 1,
      { static_cast<double>(c.strategy), c.messagesSent, c.bytesSent, c.exchanged ? 1.0 : 0.0,
        c.exchangeBytesSent } });
  }
  if (!f.opacity.empty())
  {
    FieldArray a{ Opacity, 2, {} };
    for (const auto& p : f.opacity)
    {
      a.values.push_back(p[0]);
      a.values.push_back(p[1]);
    }
    out.push_back(a);
  }
  return out;
}

bool hasRange(const std::function<std::vector<double>(const char* name)>& get)
{
  return get(Range).size() == 2;
}

OutputFields unpackOutputFields(
  const std::function<std::vector<double>(const char* name)>& get, const std::string& rowOrder)
{
  OutputFields f;
  f.rowOrder = rowOrder;
  const auto bins = get(Bins);
  if (bins.size() == 1)
  {
    f.bins = static_cast<int>(bins[0]);
  }
  const auto range = get(Range);
  if (range.size() == 2)
  {
    f.range = { { range[0], range[1] } };
  }
  const auto cam = get(Camera);
  if (cam.size() == 12)
  {
    StoreCamera c;
    for (int a = 0; a < 3; ++a)
    {
      c.position[static_cast<std::size_t>(a)] = cam[static_cast<std::size_t>(a)];
      c.focalPoint[static_cast<std::size_t>(a)] = cam[static_cast<std::size_t>(3 + a)];
      c.viewUp[static_cast<std::size_t>(a)] = cam[static_cast<std::size_t>(6 + a)];
    }
    c.viewAngle = cam[9];
    c.parallelProjection = cam[10] != 0.0;
    c.parallelScale = cam[11];
    f.camera = c;
  }
  const auto sampling = get(Sampling);
  if (sampling.size() == 2)
  {
    f.sampling = OutputFields::Sampling{ sampling[0], sampling[1] };
  }
  f.layerBoundaries = get(LayerBoundaries);
  const auto origin = get(MomentOrigin);
  if (origin.size() == 1)
  {
    f.momentOrigin = origin[0];
  }
  const auto opacity = get(Opacity);
  for (std::size_t i = 0; i + 1 < opacity.size(); i += 2)
  {
    f.opacity.push_back({ { opacity[i], opacity[i + 1] } });
  }
  const auto timings = get(Timings);
  const auto samples = get(Samples);
  const auto threads = get(Threads);
  if (timings.size() == 4 && samples.size() == 1 && threads.size() == 1)
  {
    f.timings = OutputFields::Timings{ timings[0], timings[1], timings[2], timings[3], samples[0],
      static_cast<int>(threads[0]) };
  }
  const auto rows = get(Rows);
  if (rows.size() == 2)
  {
    f.rows = std::array<int, 2>{ { static_cast<int>(rows[0]), static_cast<int>(rows[1]) } };
  }
  const auto size = get(ImageSize);
  if (size.size() == 2)
  {
    f.imageSize = std::array<int, 2>{ { static_cast<int>(size[0]), static_cast<int>(size[1]) } };
  }
  const auto comp = get(Compositing);
  if (comp.size() == 5)
  {
    f.compositing = OutputFields::Compositing{ static_cast<int>(comp[0]), comp[1], comp[2],
      comp[3] != 0.0, comp[4] };
  }
  return f;
}

EntryMeta entryMetaOf(const OutputFields& f, EntryMeta m)
{
  m.range = f.range;
  if (f.camera)
  {
    m.camera = f.camera;
  }
  if (f.sampling)
  {
    m.sampleDistance = f.sampling->sampleDistance;
    m.unitDistance = f.sampling->unitDistance;
  }
  if (f.momentOrigin)
  {
    m.momentOrigin = *f.momentOrigin;
  }
  if (!f.opacity.empty())
  {
    m.opacity = f.opacity;
  }
  if (f.timings)
  {
    const auto& t = *f.timings;
    const double perThread = t.sampling > 0 && t.threads > 0 ? t.samples / t.sampling / t.threads : 0.0;
    m.timings = Json{ { "total_s", t.total }, { "sampling_s", t.sampling },
      { "samples", static_cast<long long>(t.samples) }, { "threads", t.threads },
      { "samples_per_second_per_thread", perThread }, { "exchange_s", t.exchange },
      { "compositing_s", t.compositing } };
  }
  if (f.compositing)
  {
    const auto& c = *f.compositing;
    if (!m.extra.is_object())
    {
      m.extra = Json::object();
    }
    Json comp = Json::object();
    comp["strategy"] = strategyName(static_cast<CompositeStrategy>(c.strategy));
    comp["messages_sent_rank0"] = static_cast<long long>(c.messagesSent);
    comp["bytes_sent_rank0"] = static_cast<long long>(c.bytesSent);
    comp["boundary_exchange"] = c.exchanged;
    comp["boundary_bytes_sent_rank0"] = static_cast<long long>(c.exchangeBytesSent);
    m.extra["compositing"] = comp;
  }
  return m;
}
}
