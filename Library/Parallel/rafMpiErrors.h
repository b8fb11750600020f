// Errors under MPI: a rank that fails must not leave the others waiting in a collective. Before
// every collective step all ranks agree on whether any failed, and all then fail with the same
// message, which names the failing ranks.
#ifndef rafMpiErrors_h
#define rafMpiErrors_h

#include <mpi.h>

#include <string>
#include <vector>

namespace raf
{
/// Collective over `comm`. `local` is this rank's error ("" when fine). Returns "" when every
/// rank is fine, else "rank R: message" for each failing rank, joined by "; " (the same string
/// on every rank; each message cut at 1000 characters).
std::string agreeOnErrors(MPI_Comm comm, const std::string& local);

/// One rank's outcome of a step: `code` 0 when it is fine, else its error code and message;
/// `part` says what the rank holds ("extent [..]"), for messages naming it.
struct RankOutcome
{
  int code = 0;
  std::string message;
  std::string part;
};

/// The agreed failure of a step (code 0: every rank was fine).
struct AgreedError
{
  int code = 0;
  std::string message;
  explicit operator bool() const { return this->code != 0; }
};

/// Every rank's outcome (index = rank) -> one failure: the code of the lowest failing rank, and
/// the message every rank gave alike on its own, else one line per distinct message in the
/// order of the first rank giving it, naming the ranks that gave it with their parts:
/// "ranks 1 (extent [..]), 3 (extent [..]): message". Pure: every rank computes the same.
AgreedError composeErrors(const std::vector<RankOutcome>& outcomes);

/// Collective over `comm` (MPI_COMM_NULL: this rank alone): every rank passes its own outcome
/// and gets the same composeErrors of all of them (messages cut at 2000 characters, parts at
/// 200).
AgreedError agreeOnErrorCodes(MPI_Comm comm, const RankOutcome& mine);
}

#endif
