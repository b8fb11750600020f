#include "rafMpiErrors.h"

#include "rafMpiGatherStrings.h"

#include <algorithm>
#include <vector>

namespace raf
{
std::string agreeOnErrors(MPI_Comm comm, const std::string& local)
{
  constexpr int Limit = 1000;
  int size = 1;
  MPI_Comm_size(comm, &size);
  const int mine = static_cast<int>(std::min<std::size_t>(local.size(), Limit));
  int longest = 0;
  MPI_Allreduce(&mine, &longest, 1, MPI_INT, MPI_MAX, comm);
  if (longest == 0)
  {
    return "";
  }
  std::vector<char> send(static_cast<std::size_t>(longest), '\0');
  std::copy(local.begin(), local.begin() + mine, send.begin());
  std::vector<char> all(static_cast<std::size_t>(longest) * size);
  MPI_Allgather(send.data(), longest, MPI_CHAR, all.data(), longest, MPI_CHAR, comm);
  std::string joined;
  for (int r = 0; r < size; ++r)
  {
    const char* m = all.data() + static_cast<std::size_t>(r) * longest;
    const std::string text(m, std::find(m, m + longest, '\0'));
    if (!text.empty())
    {
      joined += (joined.empty() ? "" : "; ") + std::string("rank ") + std::to_string(r) + ": " + text;
    }
  }
  return joined;
}

AgreedError composeErrors(const std::vector<RankOutcome>& outcomes)
{
  AgreedError out;
  const auto first = std::find_if(
    outcomes.begin(), outcomes.end(), [](const RankOutcome& o) { return o.code != 0; });
  if (first == outcomes.end())
  {
    return out;
  }
  out.code = first->code;
  const bool alike = std::all_of(outcomes.begin(), outcomes.end(),
    [&](const RankOutcome& o) { return o.code != 0 && o.message == outcomes[0].message; });
  if (alike)
  {
    out.message = outcomes[0].message;
    return out;
  }
  // One line per distinct message, in the order of the first rank giving it.
  std::vector<std::string> distinct;
  std::vector<std::vector<std::size_t>> who;
  for (std::size_t r = 0; r < outcomes.size(); ++r)
  {
    if (outcomes[r].code == 0)
    {
      continue;
    }
    const auto at = std::find(distinct.begin(), distinct.end(), outcomes[r].message);
    if (at == distinct.end())
    {
      distinct.push_back(outcomes[r].message);
      who.push_back({ r });
    }
    else
    {
      who[static_cast<std::size_t>(at - distinct.begin())].push_back(r);
    }
  }
  for (std::size_t d = 0; d < distinct.size(); ++d)
  {
    std::string line = who[d].size() == 1 ? "rank " : "ranks ";
    for (std::size_t i = 0; i < who[d].size(); ++i)
    {
      const RankOutcome& o = outcomes[who[d][i]];
      line += (i ? ", " : "") + std::to_string(who[d][i]) +
        (o.part.empty() ? std::string() : " (" + o.part + ")");
    }
    out.message += (d ? "\n" : "") + line + ": " + distinct[d];
  }
  return out;
}

AgreedError agreeOnErrorCodes(MPI_Comm comm, const RankOutcome& mine)
{
  int size = 1;
  if (comm != MPI_COMM_NULL)
  {
    MPI_Comm_size(comm, &size);
  }
  if (size == 1)
  {
    return composeErrors({ mine });
  }
  std::vector<int> codes(static_cast<std::size_t>(size));
  int code = mine.code;
  MPI_Allgather(&code, 1, MPI_INT, codes.data(), 1, MPI_INT, comm);
  if (std::all_of(codes.begin(), codes.end(), [](int c) { return c == 0; }))
  {
    return AgreedError();
  }
  // Message and part travel together, split at a unit separator.
  const std::string text =
    code ? mine.message.substr(0, 2000) + '\x1f' + mine.part.substr(0, 200) : std::string();
  const std::vector<std::string> texts = allGatherStrings(comm, text);
  std::vector<RankOutcome> outcomes(static_cast<std::size_t>(size));
  for (std::size_t r = 0; r < outcomes.size(); ++r)
  {
    const std::string& m = texts[r];
    const auto cut = m.find('\x1f');
    outcomes[r].code = codes[r];
    outcomes[r].message = m.substr(0, cut);
    outcomes[r].part = cut == std::string::npos ? std::string() : m.substr(cut + 1);
  }
  return composeErrors(outcomes);
}
}
