// The cost report of an in-situ run (docs/insitu.md, Table 1): what the adaptor measured and
// what the simulation recorded (raf_insitu_record), per step, agreed over the ranks.
#ifndef rafInsituReport_h
#define rafInsituReport_h

#include "rafInsituInternal.h"

#include <map>
#include <string>

namespace raf
{
namespace insitu
{
/// A figure the simulation recorded: its sum and number of samples on this rank.
struct Record
{
  double sum = 0.0;
  std::int64_t count = 0;
};

/// Collective: the report of a run from every rank's figures. `records` are the simulation's,
/// `st` the adaptor's totals, `first` and `firstTotal` the first triggered step (kept apart:
/// it holds the set-up), `writeBehind` rank 0's writer thread's seconds over the run and
/// `writeBehindCpu` its CPU time. Only what was measured gets a key.
Json gatherReport(MPI_Comm comm, int size, const Config& c,
  const std::map<std::string, Record>& records, const raf_insitu_stats& st, const Figures& first,
  double firstTotal, double writeBehind, double writeBehindCpu);

/// The report as the Markdown table printed at finalize.
std::string reportText(const Json& report);
}
}

#endif
