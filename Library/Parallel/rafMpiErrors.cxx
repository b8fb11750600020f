#include "rafMpiErrors.h"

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
}
