// Errors under MPI: a rank that fails must not leave the others waiting in a collective. Before
// every collective step all ranks agree on whether any failed, and all then fail with the same
// message, which names the failing ranks.
#ifndef rafMpiErrors_h
#define rafMpiErrors_h

#include <mpi.h>

#include <string>

namespace raf
{
/// Collective over `comm`. `local` is this rank's error ("" when fine). Returns "" when every
/// rank is fine, else "rank R: message" for each failing rank, joined by "; " (the same string
/// on every rank; each message cut at 1000 characters).
std::string agreeOnErrors(MPI_Comm comm, const std::string& local);
}

#endif
