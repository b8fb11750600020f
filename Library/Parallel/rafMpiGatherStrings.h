// Every rank's string on every rank: the one variable-length gather that error agreement and
// the in-situ cost report (whose figure names may differ between ranks) both need.
#ifndef rafMpiGatherStrings_h
#define rafMpiGatherStrings_h

#include <mpi.h>

#include <string>
#include <vector>

namespace raf
{
/// Collective over `comm` (every rank must call it). Returns the `mine` of every rank, in rank
/// order. With MPI_COMM_NULL or one rank, returns { mine }.
std::vector<std::string> allGatherStrings(MPI_Comm comm, const std::string& mine);
}

#endif
