// Compositing at scales this machine cannot run, by model: the project's own CompositeSchedule
// (2-3 swap, direct send, gather) for P processes, with the bytes every rank would send and
// receive at every stage, and a latency-bandwidth prediction of the compositing time.
//
//   rafScheduleModel [--processes 240,1920,6480] [--block 27,40,40] [--image 1024] [--bins 16]
//                    [--scenario NAME,LATENCY_S,BANDWIDTH_BYTES_PER_S,OVER_FLOATS_PER_S]...
//
// The volume is a grid of px x py x pz blocks of the given voxel size (px py pz = P, chosen to
// make the whole volume as close to a cube as possible), seen in the project's default view
// (azimuth 30, elevation 25, contract's reset camera) at image x image pixels. Two byte counts:
//  - dense: every rank's IAF covers the whole image (an upper bound);
//  - footprint: each block is the identity outside its screen footprint (raf::footprint), and
//    every message carries only the part of the sender's valid rectangle in the receiver's rows,
//    exactly as raf::MpiCompositor does (valid rectangles are united stage by stage).
// Every message also carries a 16-byte header. Per stage and rank the model charges
//   t = latency * max(messages sent, received) + max(bytes sent, received) / bandwidth
//       + floats composited / over_rate
// (the rank's rows are initialised to the identity and each received rectangle is composited);
// a stage lasts as long as its slowest rank, and stages add. Contention in the network is not
// modelled (a lower bound for patterns such as direct send and gather that load one link).
// Prints one JSON object.
#include "rafBenchCommon.h"
#include "rafCamera.h"
#include "rafCompositeSchedule.h"
#include "rafFootprint.h"
#include "rafVisibilityOrder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using rafbench::marschnerLobb;
using rafbench::maxOver;
using rafbench::now;
using rafbench::parseList;
using rafbench::parseNames;
using rafbench::sumOver;

struct Scenario
{
  std::string name;
  double latency, bandwidth, over;
};

raf::PixelRect clip(const raf::PixelRect& r, const raf::RowSpan& rows)
{
  raf::PixelRect o = r;
  o.y0 = std::max(o.y0, rows.begin);
  o.y1 = std::min(o.y1, rows.end);
  if (o.empty())
  {
    o = raf::PixelRect{};
  }
  return o;
}

raf::PixelRect unite(const raf::PixelRect& a, const raf::PixelRect& b)
{
  if (a.empty())
    return b;
  if (b.empty())
    return a;
  return { std::min(a.x0, b.x0), std::max(a.x1, b.x1), std::min(a.y0, b.y0), std::max(a.y1, b.y1) };
}

/// The factorisation px * py * pz = P whose volume (px bx, py by, pz bz) is closest to a cube.
void decompose(int P, const int block[3], int dims[3])
{
  double best = 1e300;
  for (int a = 1; a <= P; ++a)
  {
    if (P % a)
      continue;
    for (int b = 1; b <= P / a; ++b)
    {
      if ((P / a) % b)
        continue;
      const int c = P / a / b;
      const double e[3] = { 1.0 * a * block[0], 1.0 * b * block[1], 1.0 * c * block[2] };
      const double ratio = *std::max_element(e, e + 3) / *std::min_element(e, e + 3);
      if (ratio < best)
      {
        best = ratio;
        dims[0] = a;
        dims[1] = b;
        dims[2] = c;
      }
    }
  }
}

struct Totals
{
  double time = 0;
};
}

int main(int argc, char** argv)
{
  std::vector<int> procs = { 240, 1920, 6480 };
  int block[3] = { 27, 40, 40 };
  int S = 1024, N = 16;
  std::vector<Scenario> scenarios;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--processes")
      procs = parseList(v);
    else if (k == "--block")
    {
      const std::vector<int> b = parseList(v);
      for (int a = 0; a < 3 && a < static_cast<int>(b.size()); ++a)
        block[a] = b[a];
    }
    else if (k == "--image")
      S = std::atoi(v.c_str());
    else if (k == "--bins")
      N = std::atoi(v.c_str());
    else if (k == "--scenario")
    {
      Scenario s;
      std::stringstream in(v);
      std::string item;
      std::getline(in, s.name, ',');
      std::getline(in, item, ',');
      s.latency = std::atof(item.c_str());
      std::getline(in, item, ',');
      s.bandwidth = std::atof(item.c_str());
      std::getline(in, item, ',');
      s.over = std::atof(item.c_str());
      scenarios.push_back(s);
    }
  }
  if (scenarios.empty())
  {
    scenarios.push_back({ "default", 5e-6, 2e9, 1e9 });
  }
  const double perPixel = (N + 1) * 4.0, header = 16.0;
  const char* names[3] = { "2-3 swap", "direct send", "gather" };
  std::string json = "{\"image\": " + std::to_string(S) + ", \"bins\": " + std::to_string(N) +
    ", \"block\": [" + std::to_string(block[0]) + ", " + std::to_string(block[1]) + ", " +
    std::to_string(block[2]) + "], \"scenarios\": [";
  for (std::size_t i = 0; i < scenarios.size(); ++i)
  {
    char line[300];
    std::snprintf(line, sizeof line,
      "%s{\"name\": \"%s\", \"latency_s\": %.6g, \"bandwidth_bytes_per_s\": %.6g, "
      "\"over_floats_per_s\": %.6g}",
      i ? ", " : "", scenarios[i].name.c_str(), scenarios[i].latency, scenarios[i].bandwidth,
      scenarios[i].over);
    json += line;
  }
  json += "], \"configurations\": [";
  for (std::size_t pi = 0; pi < procs.size(); ++pi)
  {
    const int P = procs[pi];
    int dims[3] = { 1, 1, P };
    decompose(P, block, dims);
    raf::Box global;
    std::vector<raf::Box> boxes;
    for (int a = 0; a < 3; ++a)
    {
      global.lo[a] = 0;
      global.hi[a] = static_cast<double>(dims[a]) * block[a];
    }
    for (int k = 0; k < dims[2]; ++k)
      for (int j = 0; j < dims[1]; ++j)
        for (int i = 0; i < dims[0]; ++i)
        {
          raf::Box b;
          const int c[3] = { i, j, k };
          for (int a = 0; a < 3; ++a)
          {
            b.lo[a] = static_cast<double>(c[a]) * block[a];
            b.hi[a] = static_cast<double>(c[a] + 1) * block[a];
          }
          boxes.push_back(b);
        }
    const raf::CameraSpec cam = raf::defaultCamera(global, 30.0, 25.0);
    const raf::RayCamera camera(cam, S, S);
    const std::vector<int> order = raf::visibilityOrder(boxes, std::vector<bool>(boxes.size(), false), cam);
    // Footprint of the block at each position.
    std::vector<raf::PixelRect> foot(static_cast<std::size_t>(P));
    double footPixels = 0;
    for (int q = 0; q < P; ++q)
    {
      foot[q] = clip(raf::footprint(camera, boxes[order[q]]), { 0, S });
      footPixels += static_cast<double>(foot[q].pixels());
    }
    char head[400];
    std::snprintf(head, sizeof head,
      "%s{\"processes\": %d, \"decomposition\": [%d, %d, %d], \"volume_voxels\": [%d, %d, %d], "
      "\"mean_footprint_fraction\": %.6g, \"strategies\": [",
      pi ? ", " : "", P, dims[0], dims[1], dims[2], dims[0] * block[0], dims[1] * block[1],
      dims[2] * block[2], footPixels / P / (static_cast<double>(S) * S));
    json += head;
    for (int s = 0; s < 3; ++s)
    {
      const raf::CompositeSchedule schedule(static_cast<raf::CompositeStrategy>(s), P, S);
      std::vector<raf::PixelRect> valid = foot, next(static_cast<std::size_t>(P));
      std::vector<double> totalDense(static_cast<std::size_t>(P), 0.0), totalFoot(static_cast<std::size_t>(P), 0.0);
      std::vector<double> timeDense(scenarios.size(), 0.0), timeFoot(scenarios.size(), 0.0);
      std::string stages = "[";
      raf::StagePlan plan;
      for (int st = 0; st < schedule.stages(); ++st)
      {
        std::vector<double> msgOut(P, 0), msgIn(P, 0), bOutD(P, 0), bInD(P, 0), bOutF(P, 0),
          bInF(P, 0), workD(P, 0), workF(P, 0);
        for (int q = 0; q < P; ++q)
        {
          schedule.plan(st, q, plan);
          for (const raf::Transfer& t : plan.sends)
          {
            const double dense = header + static_cast<double>(t.rows.size()) * S * perPixel;
            const double fp = header + static_cast<double>(clip(valid[q], t.rows).pixels()) * perPixel;
            msgOut[q] += 1;
            msgIn[t.peer] += 1;
            bOutD[q] += dense;
            bInD[t.peer] += dense;
            bOutF[q] += fp;
            bInF[t.peer] += fp;
          }
          raf::PixelRect u;
          const double init = static_cast<double>(plan.after.size()) * S * (N + 1);
          workD[q] = init;
          workF[q] = init;
          for (const raf::Transfer& t : plan.receives)
          {
            const raf::PixelRect r = clip(valid[t.peer], t.rows);
            u = unite(u, r);
            workD[q] += static_cast<double>(t.rows.size()) * S * (N + 1);
            workF[q] += static_cast<double>(r.pixels()) * (N + 1);
          }
          next[q] = u;
        }
        valid.swap(next);
        double mx[8] = { 0, 0, 0, 0, 0, 0, 0, 0 };
        for (int q = 0; q < P; ++q)
        {
          totalDense[q] += bOutD[q];
          totalFoot[q] += bOutF[q];
          const double v[8] = { msgOut[q], msgIn[q], bOutD[q], bInD[q], bOutF[q], bInF[q], workD[q], workF[q] };
          for (int i = 0; i < 8; ++i)
            mx[i] = std::max(mx[i], v[i]);
        }
        std::string stageTimes = "";
        for (std::size_t c = 0; c < scenarios.size(); ++c)
        {
          const Scenario& sc = scenarios[c];
          double td = 0, tf = 0;
          for (int q = 0; q < P; ++q)
          {
            const double lat = sc.latency * std::max(msgOut[q], msgIn[q]);
            td = std::max(td, lat + std::max(bOutD[q], bInD[q]) / sc.bandwidth + workD[q] / sc.over);
            tf = std::max(tf, lat + std::max(bOutF[q], bInF[q]) / sc.bandwidth + workF[q] / sc.over);
          }
          timeDense[c] += td;
          timeFoot[c] += tf;
          char line[200];
          std::snprintf(line, sizeof line, "%s\"%s\": [%.6g, %.6g]", c ? ", " : "", sc.name.c_str(), td, tf);
          stageTimes += line;
        }
        char line[900];
        std::snprintf(line, sizeof line,
          "%s{\"max_messages_sent\": %.0f, \"max_messages_received\": %.0f, "
          "\"max_bytes_sent_dense\": %.6g, \"max_bytes_received_dense\": %.6g, "
          "\"max_bytes_sent_footprint\": %.6g, \"max_bytes_received_footprint\": %.6g, "
          "\"max_floats_composited_dense\": %.6g, \"max_floats_composited_footprint\": %.6g, "
          "\"seconds_dense_footprint\": {%s}}",
          st ? ", " : "", mx[0], mx[1], mx[2], mx[3], mx[4], mx[5], mx[6], mx[7], stageTimes.c_str());
        stages += line;
      }
      stages += "]";
      const double maxDense = *std::max_element(totalDense.begin(), totalDense.end());
      const double maxFoot = *std::max_element(totalFoot.begin(), totalFoot.end());
      double sumDense = 0, sumFoot = 0;
      for (int q = 0; q < P; ++q)
      {
        sumDense += totalDense[q];
        sumFoot += totalFoot[q];
      }
      std::string times = "";
      for (std::size_t c = 0; c < scenarios.size(); ++c)
      {
        char line[200];
        std::snprintf(line, sizeof line, "%s\"%s\": {\"dense_s\": %.6g, \"footprint_s\": %.6g}",
          c ? ", " : "", scenarios[c].name.c_str(), timeDense[c], timeFoot[c]);
        times += line;
      }
      char line[1200];
      std::snprintf(line, sizeof line,
        "%s{\"strategy\": \"%s\", \"stages\": %d, \"messages\": %llu, "
        "\"bytes_sent_max_rank_dense\": %.6g, \"bytes_sent_mean_rank_dense\": %.6g, "
        "\"bytes_sent_max_rank_footprint\": %.6g, \"bytes_sent_mean_rank_footprint\": %.6g, "
        "\"predicted\": {%s}, \"per_stage\": ",
        s ? ", " : "", names[s], schedule.stages(),
        static_cast<unsigned long long>(schedule.messageCount()), maxDense, sumDense / P, maxFoot,
        sumFoot / P, times.c_str());
      json += line;
      json += stages + "}";
    }
    json += "]}";
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}
