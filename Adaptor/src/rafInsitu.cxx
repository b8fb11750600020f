// The C API of the in-situ adaptor (raf_insitu.h): the adaptor's state between calls, the
// agreement of every collective call's outcome over the ranks, and dispatch of each step to the
// native or the Catalyst path. Its parts: the configuration (rafInsituConfig.cxx), the checks
// of a block (rafInsituBlock.cxx) and of a step's blocks together (rafInsituLayout.cxx), the
// cost report (rafInsituReport.cxx), the paths (rafInsituNative.cxx, the Catalyst module
// loaded by rafInsituCatalystLoader.cxx).
#include "raf_insitu.h"

#include "rafInsituBlock.h"
#include "rafInsituDelivery.h"
#include "rafInsituInternal.h"
#include "rafInsituLayout.h"
#include "rafInsituReport.h"

#include "rafAtomicFiles.h"
#include "rafJson.h"
#include "rafMpiErrors.h"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>

namespace raf
{
namespace insitu
{
namespace
{
struct State
{
  bool initialized = false;
  MPI_Comm comm = MPI_COMM_NULL;
  int rank = 0, size = 1;
  Config config;
  std::unique_ptr<Backend> backend;
  std::unique_ptr<EntryDelivery> delivery; ///< both paths' images -> entries (rank 0 writes)
  raf_insitu_stats stats{};
  std::map<std::string, Record> records;
  StepLayout validatedLayout; ///< the gathered geometry last found valid
  /// The first triggered step, kept apart: it includes one-time set-up (the Catalyst path
  /// imports Python modules and loads the plugin there).
  Figures first;
  double firstTotal = 0.0;
  double writeBehind = 0.0; ///< rank 0's writer thread, summed over the run
  double writeBehindCpu = 0.0; ///< its CPU time
};

State& state()
{
  static State s;
  return s;
}

std::string& lastError()
{
  static std::string e;
  return e;
}

/// "step N: message", and for several distinct messages (one per line) "step N: ..." on each.
std::string stepMessage(std::int64_t step, const std::string& messages)
{
  const std::string prefix = "step " + std::to_string(step) + ": ";
  std::string out = prefix;
  for (char ch : messages)
  {
    out += ch;
    if (ch == '\n')
    {
      out += prefix;
    }
  }
  return out;
}

int setError(int code, const std::string& message)
{
  lastError() = message;
  return code;
}

/// Runs `f` on every rank and agrees on the outcome; returns the agreed code.
template <typename F>
int collective(State& s, int errorCode, F&& f)
{
  int code = 0;
  std::string message;
  try
  {
    f();
  }
  catch (const Error& e)
  {
    code = e.code();
    message = e.what();
  }
  catch (const std::exception& e)
  {
    code = errorCode;
    message = e.what();
  }
  catch (...)
  {
    code = errorCode;
    message = "unknown failure";
  }
  const AgreedError agreed = agreeOnErrorCodes(s.comm, RankOutcome{ code, message, "" });
  return agreed ? setError(agreed.code, agreed.message) : 0;
}

/// Agrees on a step's outcome: on failure, "step N: ..." for every line, the same on every rank.
int agreeOnStep(State& s, std::int64_t step, int code, const std::string& message,
  const std::string& part)
{
  const AgreedError agreed = agreeOnErrorCodes(s.comm, RankOutcome{ code, message, part });
  return agreed ? setError(agreed.code, stepMessage(step, agreed.message)) : 0;
}

void reset(State& s)
{
  s.backend.reset();
  s.delivery.reset(); // joins rank 0's writer thread
  if (s.comm != MPI_COMM_NULL)
  {
    MPI_Comm_free(&s.comm);
  }
  s = State();
}

}
}
}

using namespace raf::insitu;

extern "C"
{
void raf_insitu_block_init(raf_insitu_block* b)
{
  if (!b)
  {
    return;
  }
  std::memset(b, 0, sizeof(*b));
  for (int a = 0; a < 3; ++a)
  {
    b->spacing[a] = 1.0;
    b->extent[2 * a] = 0;
    b->extent[2 * a + 1] = -1;
    b->whole_extent[2 * a] = 0;
    b->whole_extent[2 * a + 1] = -1;
  }
}

const char* raf_insitu_last_error(void)
{
  return lastError().c_str();
}

const char* raf_insitu_status_name(int status)
{
  switch (status)
  {
    case RAF_INSITU_OK:
      return "RAF_INSITU_OK";
    case RAF_INSITU_ERROR_STATE:
      return "RAF_INSITU_ERROR_STATE";
    case RAF_INSITU_ERROR_CONFIG:
      return "RAF_INSITU_ERROR_CONFIG";
    case RAF_INSITU_ERROR_NULL:
      return "RAF_INSITU_ERROR_NULL";
    case RAF_INSITU_ERROR_EXTENT:
      return "RAF_INSITU_ERROR_EXTENT";
    case RAF_INSITU_ERROR_OVERLAP:
      return "RAF_INSITU_ERROR_OVERLAP";
    case RAF_INSITU_ERROR_ARRAY:
      return "RAF_INSITU_ERROR_ARRAY";
    case RAF_INSITU_ERROR_TYPE:
      return "RAF_INSITU_ERROR_TYPE";
    case RAF_INSITU_ERROR_GEOMETRY:
      return "RAF_INSITU_ERROR_GEOMETRY";
    case RAF_INSITU_ERROR_COMPUTE:
      return "RAF_INSITU_ERROR_COMPUTE";
    case RAF_INSITU_ERROR_WRITE:
      return "RAF_INSITU_ERROR_WRITE";
    case RAF_INSITU_ERROR_CATALYST:
      return "RAF_INSITU_ERROR_CATALYST";
    case RAF_INSITU_ERROR_MPI:
      return "RAF_INSITU_ERROR_MPI";
    default:
      return "RAF_INSITU_UNKNOWN_STATUS";
  }
}

int raf_insitu_initialize(MPI_Comm comm, const char* config)
{
  const Clock::time_point start = Clock::now();
  State& s = state();
  lastError().clear();
  if (s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_initialize: already initialized");
  }
  int mpi = 0;
  MPI_Initialized(&mpi);
  if (!mpi)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_initialize: MPI is not initialized");
  }
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized || comm == MPI_COMM_NULL)
  {
    return setError(RAF_INSITU_ERROR_STATE,
      "raf_insitu_initialize: MPI is finalized or the communicator is MPI_COMM_NULL");
  }
  if (MPI_Comm_dup(comm, &s.comm) != MPI_SUCCESS)
  {
    s.comm = MPI_COMM_NULL;
    return setError(RAF_INSITU_ERROR_MPI, "raf_insitu_initialize: MPI_Comm_dup failed");
  }
  MPI_Comm_set_errhandler(s.comm, MPI_ERRORS_RETURN);
  MPI_Comm_rank(s.comm, &s.rank);
  MPI_Comm_size(s.comm, &s.size);
  int code = collective(s, RAF_INSITU_ERROR_CONFIG,
    [&]()
    {
      s.config = readConfig(config ? config : "");
    });
  if (code)
  {
    reset(s);
    return code;
  }
  // A store to replace goes before the first step (rank 0), once everyone agreed.
  code = collective(s, RAF_INSITU_ERROR_WRITE,
    [&]()
    {
      struct stat st;
      if (s.rank == 0 && s.config.overwrite &&
        ::stat((s.config.output + "/raf.json").c_str(), &st) == 0)
      {
        raf::files::removeTree(s.config.output);
        if (::stat(s.config.output.c_str(), &st) == 0)
        {
          fail(RAF_INSITU_ERROR_WRITE, "cannot remove the old store " + s.config.output);
        }
      }
    });
  if (code)
  {
    reset(s);
    return code;
  }
  code = collective(s, RAF_INSITU_ERROR_CATALYST,
    [&]()
    {
      s.backend = s.config.mode == "catalyst" ? loadCatalyst() : newNativeBackend();
    });
  if (code)
  {
    reset(s);
    return code;
  }
  Context ctx;
  ctx.comm = s.comm;
  ctx.rank = s.rank;
  ctx.size = s.size;
  ctx.config = &s.config;
  s.delivery.reset(new EntryDelivery(ctx));
  ctx.delivery = s.delivery.get();
  code = collective(s, s.config.mode == "catalyst" ? RAF_INSITU_ERROR_CATALYST : RAF_INSITU_ERROR_COMPUTE,
    [&]() { s.backend->initialize(ctx); });
  if (code)
  {
    // The backend may hold MPI and ParaView state: finalize it before forgetting it.
    try
    {
      std::string ignored;
      int none = 0;
      s.backend->finalize(ignored, none);
    }
    catch (...)
    {
    }
    reset(s);
    return code;
  }
  s.initialized = true;
  // The set-up the paths do once (the Catalyst path imports ParaView, the plugin and its
  // script here), reported apart from the steps.
  s.records["raf_initialize_s"] = Record{ since(start), 1 };
  return RAF_INSITU_OK;
}

int raf_insitu_initialize_f(MPI_Fint comm, const char* config)
{
  return raf_insitu_initialize(MPI_Comm_f2c(comm), config);
}

int raf_insitu_is_triggered(int64_t step)
{
  const State& s = state();
  return s.initialized && s.config.triggered(step) ? 1 : 0;
}

int raf_insitu_record(const char* name, double value)
{
  State& s = state();
  lastError().clear();
  if (!s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_record: not initialized");
  }
  if (!name || !*name)
  {
    return setError(RAF_INSITU_ERROR_NULL, "raf_insitu_record: the name is null or empty");
  }
  if (!std::isfinite(value))
  {
    return setError(RAF_INSITU_ERROR_CONFIG,
      std::string("raf_insitu_record: value of '") + name + "' is not finite");
  }
  Record& r = s.records[name];
  r.sum += value;
  r.count += 1;
  return RAF_INSITU_OK;
}

int raf_insitu_get_stats(raf_insitu_stats* out)
{
  State& s = state();
  lastError().clear();
  if (!out)
  {
    return setError(RAF_INSITU_ERROR_NULL, "raf_insitu_get_stats: null pointer");
  }
  if (!s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_get_stats: not initialized");
  }
  *out = s.stats;
  return RAF_INSITU_OK;
}

int raf_insitu_execute(int64_t step, double time, const raf_insitu_block* block)
{
  const Clock::time_point start = Clock::now();
  State& s = state();
  lastError().clear();
  if (!s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_execute: not initialized");
  }
  s.stats.calls += 1;
  if (!s.config.triggered(step))
  {
    s.stats.idle_s += since(start);
    return RAF_INSITU_OK;
  }
  const Config& c = s.config;
  PreparedBlock p;
  int code = 0;
  std::string message;
  try
  {
    if (step < 0 || step > std::numeric_limits<int>::max() || !std::isfinite(time))
    {
      fail(RAF_INSITU_ERROR_CONFIG, "step must be 0.." +
          std::to_string(std::numeric_limits<int>::max()) + " and time finite");
    }
    prepareBlock(c, block, p);
  }
  catch (const Error& e)
  {
    code = e.code();
    message = e.what();
  }
  catch (const std::exception& e)
  {
    code = RAF_INSITU_ERROR_COMPUTE;
    message = e.what();
  }
  // What this rank holds, for messages naming it.
  const bool noData = !block || block->extent[1] < block->extent[0] ||
    block->extent[3] < block->extent[2] || block->extent[5] < block->extent[4];
  const std::string part = !block ? std::string("no block")
    : noData                      ? std::string("no data")
                                  : "extent " + extentText(block->extent);
  // Every rank's geometry to every rank, then the same global checks everywhere. The gather
  // also says whether any rank's own checks failed: only then do the ranks agree on the
  // messages (one round, not two, for a good step).
  const StepLayout layout = StepLayout::gather(s.comm, s.size, p, code != 0);
  if (layout.anyFailed())
  {
    if (const int agreed = agreeOnStep(s, step, code, message, part))
    {
      return agreed;
    }
  }
  if (layout != s.validatedLayout)
  {
    try
    {
      layout.check(p);
      s.validatedLayout = layout;
    }
    catch (const Error& e)
    {
      return setError(e.code(), "step " + std::to_string(step) + ": " + e.what());
    }
  }
  layout.complete(s.comm, s.rank, p);

  Figures f;
  code = 0;
  message.clear();
  try
  {
    f = s.backend->execute(step, time, p, message, code);
    // Entries rank 0's writer thread finished meanwhile; a failed one is this step's error.
    std::string written;
    int writtenCode = 0;
    const Figures done = s.delivery->collect(written, writtenCode);
    f.bytes += done.bytes;
    f.entries += done.entries;
    f.writeBehind += done.writeBehind;
    f.writeBehindCpu += done.writeBehindCpu;
    if (message.empty() && !written.empty())
    {
      message = written;
      code = writtenCode;
    }
    if (!message.empty() && code == 0)
    {
      code = RAF_INSITU_ERROR_COMPUTE;
    }
  }
  catch (const Error& e)
  {
    code = e.code();
    message = e.what();
  }
  catch (const std::exception& e)
  {
    code = s.config.mode == "catalyst" ? RAF_INSITU_ERROR_CATALYST : RAF_INSITU_ERROR_COMPUTE;
    message = e.what();
  }
  if (const int agreed = agreeOnStep(s, step, code, message, part))
  {
    return agreed;
  }
  const double total = since(start);
  if (s.stats.triggered == 0)
  {
    s.first = f;
    s.firstTotal = total;
  }
  s.stats.triggered += 1;
  s.stats.entries += f.entries;
  s.stats.total_s += total;
  s.stats.exchange_s += f.exchange;
  s.stats.sampling_s += f.sampling;
  s.stats.compositing_s += f.compositing;
  s.stats.gather_s += f.gather;
  s.stats.write_s += f.write;
  s.stats.entry_bytes += f.bytes;
  s.writeBehind += f.writeBehind;
  s.writeBehindCpu += f.writeBehindCpu;
  return RAF_INSITU_OK;
}

int raf_insitu_finalize(void)
{
  State& s = state();
  lastError().clear();
  if (!s.initialized)
  {
    return setError(RAF_INSITU_ERROR_STATE, "raf_insitu_finalize: not initialized");
  }
  Figures tail;
  int code = collective(s, s.config.mode == "catalyst" ? RAF_INSITU_ERROR_CATALYST : RAF_INSITU_ERROR_COMPUTE,
    [&]()
    {
      std::string error;
      int failed = 0;
      tail = s.backend->finalize(error, failed);
      // Every entry rank 0 still has queued is written before the report.
      std::string written;
      int writtenCode = 0;
      const Figures done = s.delivery->finish(written, writtenCode);
      tail.bytes += done.bytes;
      tail.entries += done.entries;
      tail.writeBehind += done.writeBehind;
      tail.writeBehindCpu += done.writeBehindCpu;
      if (error.empty() && !written.empty())
      {
        error = written;
        failed = writtenCode;
      }
      if (!error.empty())
      {
        fail(failed ? failed : RAF_INSITU_ERROR_WRITE, error);
      }
    });
  // Entries the writer thread finished after the last step.
  s.stats.entries += tail.entries;
  s.stats.entry_bytes += tail.bytes;
  s.writeBehind += tail.writeBehind;
  s.writeBehindCpu += tail.writeBehindCpu;
  const Json report =
    gatherReport(s.comm, s.size, s.config, s.records, s.stats, s.first, s.firstTotal, s.writeBehind,
      s.writeBehindCpu);
  if (s.rank == 0)
  {
    if (s.config.report)
    {
      std::fputs(reportText(report).c_str(), stdout);
      std::fflush(stdout);
    }
    struct stat sb;
    if (::stat((s.config.output + "/raf.json").c_str(), &sb) == 0)
    {
      try
      {
        raf::files::replaceFile(s.config.output + "/insitu_report.json",
          raf::formatJson(report, "insitu_report.json"));
      }
      catch (const std::exception& e)
      {
        if (!code)
        {
          code = setError(RAF_INSITU_ERROR_WRITE, std::string("cannot write the report: ") + e.what());
        }
      }
    }
  }
  int written = code;
  MPI_Bcast(&written, 1, MPI_INT, 0, s.comm);
  if (written && !code)
  {
    code = setError(written, "rank 0 could not finalize the store (see its message)");
  }
  const std::string keep = lastError();
  reset(s);
  lastError() = keep;
  return code;
}
}
