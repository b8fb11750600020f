// The cost report of a run (Table 1): every figure's per-rank mean, then the maximum (times) or
// the sum (bytes) over the ranks, as JSON (insitu_report.json) and as a Markdown table.
#include "rafInsituReport.h"

#include "rafMpiGatherStrings.h"

#include <algorithm>
#include <iomanip>
#include <sstream>

namespace raf
{
namespace insitu
{
namespace
{
struct ReportValue
{
  double mean = 0.0; ///< per sample: max over ranks (times) or sum over ranks (bytes)
  std::int64_t samples = 0;
};

Json buildReport(const Config& c, int ranks, const std::map<std::string, ReportValue>& v,
  double entryBytes, std::int64_t triggered, std::int64_t calls, std::int64_t entries)
{
  auto mean = [&](const std::string& k) { return v.count(k) ? v.at(k).mean : 0.0; };
  Json r = Json::object();
  r["format"] = "raf-insitu-report";
  r["path"] = c.mode;
  r["generator"] = std::string("raf_insitu ") + version();
  r["ranks"] = ranks;
  r["image"] = Json::array({ c.width, c.height });
  r["bins"] = c.bins;
  r["views"] = static_cast<int>(c.views.size());
  r["encoding"] = c.encoding;
  r["frequency"] = c.frequency;
  r["calls"] = calls;
  r["triggered_steps"] = triggered;
  r["entries"] = entries;
  // Only what was measured: a figure no rank recorded (no raw write in this run, no step that
  // rendered nothing) has no key, rather than a 0 that reads as a measurement.
  auto has = [&](const std::string& k) { return v.count(k) > 0 && v.at(k).samples > 0; };
  Json per = Json::object();
  const double sim = mean("simulation_s");
  const bool hasSim = has("simulation_s") && sim > 0;
  auto put = [&](const char* key, const char* figure)
  {
    if (has(figure))
    {
      per[key] = mean(figure);
    }
  };
  auto percent = [&](const char* key, const char* figure)
  {
    if (hasSim && has(figure))
    {
      per[key] = 100.0 * mean(figure) / sim;
    }
  };
  put("simulation_s", "simulation_s");
  put("raw_write_s", "raw_write_s");
  put("raf_total_s", "raf_total_s");
  put("raf_first_step_s", "raf_first_step_s");
  put("initialize_s", "raf_initialize_s");
  put("boundary_exchange_s", "raf_exchange_s");
  put("iaf_construction_s", "raf_sampling_s");
  put("iaf_compositing_s", "raf_compositing_s");
  put("gather_s", "raf_gather_s");
  put("raf_writing_s", "raf_write_s");
  put("raf_writing_behind_s", "raf_write_behind_s");
  put("raf_writing_behind_cpu_s", "raf_write_behind_cpu_s");
  percent("raf_percent_of_step", "raf_total_s");
  percent("raw_write_percent_of_step", "raw_write_s");
  put("idle_call_s", "idle_s");
  percent("idle_percent_of_step", "idle_s");
  put("raw_bytes", "raw_bytes");
  if (triggered > 0)
  {
    per["raf_entry_bytes"] = entryBytes / triggered;
  }
  r["per_step"] = per;
  Json other = Json::object();
  for (const auto& kv : v)
  {
    static const char* known[] = { "simulation_s", "raw_write_s", "raw_bytes", "raf_total_s",
      "raf_first_step_s", "raf_initialize_s",
      "raf_exchange_s", "raf_sampling_s", "raf_compositing_s", "raf_gather_s", "raf_write_s",
      "raf_write_behind_s", "raf_write_behind_cpu_s", "idle_s" };
    if (std::find_if(std::begin(known), std::end(known),
          [&](const char* k) { return kv.first == k; }) == std::end(known))
    {
      other[kv.first] = kv.second.mean;
    }
  }
  if (!other.empty())
  {
    r["recorded"] = other;
  }
  r["note"] = "per-step means of what was measured (a figure nobody recorded is absent); times "
              "are the maximum over ranks of each rank's mean, bytes the sum over ranks; RAF "
              "rows are per triggered step (without the first, raf_first_step_s, which "
              "includes the set-up, when there are more), idle_call_s per step that renders "
              "nothing";
  return r;
}

std::string formatSeconds(double s)
{
  std::ostringstream o;
  if (s == 0.0)
  {
    o << "0";
  }
  else if (s < 1e-3)
  {
    o << std::setprecision(3) << s * 1e6 << " us";
  }
  else if (s < 1.0)
  {
    o << std::fixed << std::setprecision(2) << s * 1e3 << " ms";
  }
  else
  {
    o << std::fixed << std::setprecision(3) << s << " s";
  }
  return o.str();
}

std::string formatBytes(double b)
{
  std::ostringstream o;
  if (b >= 1024.0 * 1024.0)
  {
    o << std::fixed << std::setprecision(2) << b / (1024.0 * 1024.0) << " MiB";
  }
  else if (b >= 1024.0)
  {
    o << std::fixed << std::setprecision(1) << b / 1024.0 << " KiB";
  }
  else
  {
    o << static_cast<long long>(b) << " B";
  }
  return o.str();
}

}

std::string reportText(const Json& r)
{
  const Json& p = r["per_step"];
  const double sim = p.contains("simulation_s") ? p["simulation_s"].get<double>() : 0.0;
  auto pct = [&](double t)
  {
    std::ostringstream o;
    if (sim > 0)
    {
      o << std::fixed << std::setprecision(2) << 100.0 * t / sim << " %";
    }
    else
    {
      o << "-";
    }
    return o.str();
  };
  std::ostringstream o;
  o << "RAF in situ report: path " << r["path"].get<std::string>() << ", " << r["ranks"]
    << " rank(s), image " << r["image"][0] << " x " << r["image"][1] << ", " << r["bins"]
    << " bins, " << r["views"] << " view(s), " << r["encoding"].get<std::string>() << ", "
    << r["triggered_steps"] << " of " << r["calls"] << " steps rendered\n";
  o << "| per step | time | % of simulation step |\n|---|---:|---:|\n";
  // Rows for the figures the report holds (what was measured), none for the others.
  auto row = [&](const char* label, const char* key)
  {
    if (!p.contains(key))
    {
      return;
    }
    const double t = p[key].get<double>();
    o << "| " << label << " | " << formatSeconds(t) << " | " << pct(t) << " |\n";
  };
  row("simulation", "simulation_s");
  row("raw field write (MPI-IO)", "raw_write_s");
  row("RAF total (triggered step)", "raf_total_s");
  row("- boundary exchange", "boundary_exchange_s");
  row("- IAF construction", "iaf_construction_s");
  row("- IAF compositing", "iaf_compositing_s");
  row("- gather to rank 0", "gather_s");
  row("- RAF writing (on the step: handing over)", "raf_writing_s");
  row("RAF writing, writer thread (off the step)", "raf_writing_behind_s");
  row("RAF writing, writer thread's CPU time", "raf_writing_behind_cpu_s");
  row("first triggered step (with set-up)", "raf_first_step_s");
  row("adaptor initialize (once)", "initialize_s");
  row("adaptor, step not triggered", "idle_call_s");
  if (p.contains("raw_bytes"))
  {
    o << "| bytes: raw field per write | " << formatBytes(p["raw_bytes"].get<double>())
      << " | |\n";
  }
  if (p.contains("raf_entry_bytes"))
  {
    o << "| bytes: RAF entries per triggered step | "
      << formatBytes(p["raf_entry_bytes"].get<double>()) << " | |\n";
  }
  return o.str();
}

Json gatherReport(MPI_Comm comm, int size, const Config& c,
  const std::map<std::string, Record>& records, const raf_insitu_stats& st, const Figures& first,
  double firstTotal, double writeBehind, double writeBehindCpu)
{
  std::map<std::string, Record> rec = records;
  auto put = [&](const char* k, double sum, std::int64_t n)
  {
    if (n > 0)
    {
      rec[k] = Record{ sum, n };
    }
  };
  // Means over the triggered steps after the first (which holds the set-up), when there are.
  const bool skip = st.triggered >= 2;
  const std::int64_t nt = skip ? st.triggered - 1 : st.triggered;
  put("raf_total_s", st.total_s - (skip ? firstTotal : 0.0), nt);
  put("raf_exchange_s", st.exchange_s - (skip ? first.exchange : 0.0), nt);
  put("raf_sampling_s", st.sampling_s - (skip ? first.sampling : 0.0), nt);
  put("raf_compositing_s", st.compositing_s - (skip ? first.compositing : 0.0), nt);
  put("raf_gather_s", st.gather_s - (skip ? first.gather : 0.0), nt);
  put("raf_write_s", st.write_s - (skip ? first.write : 0.0), nt);
  put("raf_first_step_s", firstTotal, st.triggered > 0 ? 1 : 0);
  if (writeBehind > 0.0)
  {
    put("raf_write_behind_s", writeBehind, st.triggered); // every step's, first included
    put("raf_write_behind_cpu_s", writeBehindCpu, st.triggered);
  }
  put("idle_s", st.idle_s, st.calls - st.triggered);
  // Names differ between ranks in principle: agree on the union (rank 0's names, broadcast,
  // plus everyone's through a gather of the concatenated names).
  std::string names;
  for (const auto& kv : rec)
  {
    names += kv.first + '\n';
  }
  std::vector<std::string> keys;
  {
    std::string joined;
    for (const auto& n : allGatherStrings(comm, names))
    {
      joined += n;
    }
    std::stringstream ss(joined);
    std::string k;
    while (std::getline(ss, k))
    {
      if (!k.empty() && std::find(keys.begin(), keys.end(), k) == keys.end())
      {
        keys.push_back(k);
      }
    }
    std::sort(keys.begin(), keys.end());
  }
  std::map<std::string, ReportValue> values;
  for (const auto& k : keys)
  {
    const bool bytes = k.size() >= 5 && k.compare(k.size() - 5, 5, "bytes") == 0;
    const auto it = rec.find(k);
    double m = it != rec.end() && it->second.count > 0 ? it->second.sum / it->second.count : 0.0;
    double out = 0.0;
    MPI_Allreduce(&m, &out, 1, MPI_DOUBLE, bytes ? MPI_SUM : MPI_MAX, comm);
    // Samples of the rank that recorded most (a figure only some ranks record still counts).
    long long n = it != rec.end() ? static_cast<long long>(it->second.count) : 0, most = 0;
    MPI_Allreduce(&n, &most, 1, MPI_LONG_LONG, MPI_MAX, comm);
    values[k] = ReportValue{ out, static_cast<std::int64_t>(most) };
  }
  double entryBytes = 0.0;
  MPI_Allreduce(&st.entry_bytes, &entryBytes, 1, MPI_DOUBLE, MPI_MAX, comm);
  return buildReport(c, size, values, entryBytes, st.triggered, st.calls, st.entries);
}
}
}
