// A command-line driver of the C++ store library, for the tests that compare it with the Python
// package (test_cross_language.py):
//
//   rafStoreTool dump STORE OUTDIR
//       decodes every array of every entry with the C++ reader into OUTDIR/<entry>_<array>.f32
//       (raw little-endian float32), the arrays of each depth layer into
//       OUTDIR/<entry>_layer_NN_<array>.f32, and writes OUTDIR/summary.json describing them
//   rafStoreTool check STORE
//       opens STORE and decodes every array and ground truth of every entry, writing nothing:
//       status 0 when it reads cleanly, 2 with the reader's one-line error otherwise (the hostile
//       corpus, test_hostile.py, and the mutation fuzzer run the C++ reader through this)
//   rafStoreTool encode SOURCE DEST ENCODING [PARAMS_JSON] [--overwrite | --append]
//       reads SOURCE with the C++ reader and writes its entries with the C++ writer in ENCODING,
//       as a new store (writeStore) or one appendEntry per entry
//   rafStoreTool time-write SOURCE SCRATCH ENCODING [REPEATS [PARAMS_JSON ...]]
//       reads SOURCE's entries once, then writes them REPEATS times (default 3) as a float32
//       store and as an ENCODING store under SCRATCH, alternating, in this one process; prints
//       the best wall time of each, their ratio and their payload bytes (without JSON, Cinema
//       index and previews) as JSON (the
//       write-time benchmark of docs/format.md: a ratio measured in one process is fair on a
//       loaded machine). With PARAMS_JSON objects (e.g. '{"level": 6}' '{"level": 9}') each is
//       a candidate of its own, written in turn within every repeat, one JSON line each
//
// Errors print one line to stderr and exit with status 2.
#include "rafEncodings.h"
#include "rafStoreReader.h"
#include "rafStoreWriter.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace
{
void dump(const std::string& store, const std::string& out)
{
  const raf::StoreReader r(store);
  std::filesystem::create_directories(out);
  raf::Json entries = raf::Json::array();
  for (const auto& e : r.entries())
  {
    raf::Json arrays = raf::Json::object();
    const std::string prefix =
      "t" + std::to_string(e.timeStep()) + "_v" + std::to_string(e.view()) + "_";
    for (const auto& name : e.arrayNames())
    {
      const std::vector<float> values = e.readArray(name);
      const std::string file = prefix + name + ".f32";
      const auto bytes = raf::float32Bytes(values.data(), values.size());
      std::ofstream(std::filesystem::path(out) / file, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      arrays[name] = { { "file", file }, { "shape", e.arrayShape(name) },
        { "bytes", e.arrayBytes(name) } };
    }
    raf::Json layers = raf::Json::array();
    for (int l = 0; e.hasLayers() && l < e.depthLayers(); ++l)
    {
      raf::Json layer = raf::Json::object();
      char tag[16];
      std::snprintf(tag, sizeof(tag), "layer_%02d_", l);
      for (const auto& name : e.arrayNames())
      {
        if (name.rfind("ground_truth", 0) == 0)
        {
          continue;
        }
        const std::vector<float> values = e.readLayerArray(l, name);
        const std::string file = prefix + tag + name + ".f32";
        const auto bytes = raf::float32Bytes(values.data(), values.size());
        std::ofstream(std::filesystem::path(out) / file, std::ios::binary)
          .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
        layer[name] = { { "file", file }, { "shape", e.arrayShape(name) },
          { "bytes", e.layerArrayBytes(l, name) } };
      }
      layers.push_back(layer);
    }
    const raf::EntryMeta d = e.describe();
    raf::Json described = { { "range", d.range }, { "opacity", d.opacity },
      { "has_camera", d.camera.has_value() }, { "extra", d.extra } };
    entries.push_back({ { "time_step", e.timeStep() }, { "view", e.view() }, { "time", e.time() },
      { "encoding", e.encoding() }, { "size", { e.width(), e.height() } }, { "bins", e.bins() },
      { "channels", e.channels() }, { "arrays", arrays }, { "describe", described },
      { "depth_layers", e.depthLayers() }, { "layer_boundaries", e.layerBoundaries() },
      { "layers", layers },
      { "moment_origin",
        e.hasArray("optical_depth_moment1") ? raf::Json(e.momentOrigin()) : raf::Json() } });
  }
  std::ofstream(std::filesystem::path(out) / "summary.json")
    << raf::formatJson({ { "is_store", r.isStore() }, { "entries", entries } }, "summary");
}

void check(const std::string& store)
{
  const raf::StoreReader r(store);
  for (const auto& e : r.entries())
  {
    for (const auto& name : e.arrayNames())
    {
      e.readArray(name);
    }
    if (e.hasGroundTruth())
    {
      e.readGroundTruth();
    }
    for (int l = 0; e.hasLayers() && l < e.depthLayers(); ++l)
    {
      e.readLayer(l);
    }
  }
}

raf::EntryData entryData(const raf::StoreEntry& e)
{
  raf::EntryData d;
  d.timeStep = e.timeStep();
  d.time = e.time();
  d.view = e.view();
  d.arrays = e.readArrays();
  d.meta = e.describe();
  if (e.hasGroundTruth())
  {
    d.groundTruth = e.readGroundTruth();
  }
  for (int l = 0; e.hasLayers() && l < e.depthLayers(); ++l)
  {
    d.layers.push_back(e.readLayer(l));
  }
  d.layerBoundaries = e.layerBoundaries();
  return d;
}

void encode(const std::string& source, const std::string& dest, const raf::Encoding& encoding,
  bool overwrite, bool append)
{
  const raf::StoreReader r(source);
  std::vector<raf::EntryData> entries;
  for (const auto& e : r.entries())
  {
    entries.push_back(entryData(e));
  }
  if (append)
  {
    for (const auto& e : entries)
    {
      raf::appendEntry(dest, e, encoding);
    }
    return;
  }
  raf::writeStore(dest, entries, encoding, overwrite);
}

// Bytes of a store's payload files: everything but its JSON, its Cinema index and the previews.
std::uintmax_t payloadBytes(const std::string& path)
{
  std::uintmax_t total = 0;
  for (const auto& f : std::filesystem::recursive_directory_iterator(path))
  {
    const std::string name = f.path().filename().string();
    if (f.is_regular_file() && f.path().extension() != ".json" && name != "data.csv" &&
      name != "preview.png")
    {
      total += f.file_size();
    }
  }
  return total;
}

void timeWrite(const std::string& source, const std::string& scratch, const std::string& encoding,
  const std::vector<raf::Json>& candidates, int repeats)
{
  const raf::StoreReader r(source);
  std::vector<raf::EntryData> entries;
  for (const auto& e : r.entries())
  {
    entries.push_back(entryData(e));
  }
  std::filesystem::create_directories(scratch);
  auto best = [&](const raf::Encoding& enc, const std::string& name, double& seconds,
                std::uintmax_t& bytes)
  {
    const std::string dest = (std::filesystem::path(scratch) / name).string();
    const auto t0 = std::chrono::steady_clock::now();
    raf::writeStore(dest, entries, enc, true);
    const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    seconds = seconds < 0 ? s : std::min(seconds, s);
    bytes = payloadBytes(dest);
    std::filesystem::remove_all(dest);
  };
  double f32 = -1;
  std::uintmax_t f32Bytes = 0;
  std::vector<double> other(candidates.size(), -1.0);
  std::vector<std::uintmax_t> bytes(candidates.size(), 0);
  for (int i = 0; i < repeats; ++i)
  {
    best({ "float32", raf::Json() }, "float32.raf", f32, f32Bytes);
    for (std::size_t c = 0; c < candidates.size(); ++c)
    {
      best({ encoding, candidates[c] }, "encoded.raf", other[c], bytes[c]);
    }
  }
  for (std::size_t c = 0; c < candidates.size(); ++c)
  {
    raf::Json out = raf::Json::object();
    out["float32_s"] = f32;
    out["float32_payload_bytes"] = f32Bytes;
    out["encoding"] = encoding;
    out["params"] = candidates[c];
    out["encoding_s"] = other[c];
    out["encoding_payload_bytes"] = bytes[c];
    out["ratio"] = other[c] / f32;
    out["repeats"] = repeats;
    std::cout << out.dump() << "\n";
  }
}
}

int main(int argc, char** argv)
{
  try
  {
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() == 2 && args[0] == "check")
    {
      check(args[1]);
      return 0;
    }
    if (args.size() == 3 && args[0] == "dump")
    {
      dump(args[1], args[2]);
      return 0;
    }
    if (args.size() >= 4 && args[0] == "encode")
    {
      raf::Encoding encoding{ args[3], raf::Json() };
      bool overwrite = false, append = false;
      for (std::size_t i = 4; i < args.size(); ++i)
      {
        if (args[i] == "--overwrite")
        {
          overwrite = true;
        }
        else if (args[i] == "--append")
        {
          append = true;
        }
        else
        {
          encoding.params = raf::Json::parse(args[i]);
        }
      }
      encode(args[1], args[2], encoding, overwrite, append);
      return 0;
    }
    if (args.size() >= 4 && args[0] == "time-write")
    {
      const int repeats = args.size() >= 5 ? std::stoi(args[4]) : 3;
      std::vector<raf::Json> candidates;
      for (std::size_t i = 5; i < args.size(); ++i)
      {
        candidates.push_back(raf::Json::parse(args[i]));
      }
      if (candidates.empty())
      {
        candidates.push_back(raf::Json());
      }
      timeWrite(args[1], args[2], args[3], candidates, std::max(repeats, 1));
      return 0;
    }
    std::cerr << "usage: rafStoreTool check STORE | dump STORE OUTDIR | encode SOURCE DEST ENCODING "
                 "[PARAMS_JSON] [--overwrite|--append] | time-write SOURCE SCRATCH ENCODING "
                 "[REPEATS [PARAMS_JSON ...]]\n";
    return 2;
  }
  catch (const std::exception& e)
  {
    std::cerr << "rafStoreTool: " << e.what() << "\n";
    return 2;
  }
  catch (...)
  {
    std::cerr << "rafStoreTool: unknown error\n";
    return 2;
  }
}
