#include "rafMpiGatherStrings.h"

#include <algorithm>

namespace raf
{
std::vector<std::string> allGatherStrings(MPI_Comm comm, const std::string& mine)
{
  int size = 1;
  if (comm != MPI_COMM_NULL)
  {
    MPI_Comm_size(comm, &size);
  }
  if (size == 1)
  {
    return { mine };
  }
  int len = static_cast<int>(mine.size());
  std::vector<int> lens(static_cast<std::size_t>(size)), offs(static_cast<std::size_t>(size));
  MPI_Allgather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, comm);
  int total = 0;
  for (int r = 0; r < size; ++r)
  {
    offs[static_cast<std::size_t>(r)] = total;
    total += lens[static_cast<std::size_t>(r)];
  }
  // At least one byte: some MPI implementations reject a null receive buffer.
  std::vector<char> all(static_cast<std::size_t>(std::max(1, total)));
  MPI_Allgatherv(mine.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR, comm);
  std::vector<std::string> out(static_cast<std::size_t>(size));
  for (std::size_t r = 0; r < out.size(); ++r)
  {
    out[r].assign(all.data() + offs[r], static_cast<std::size_t>(lens[r]));
  }
  return out;
}
}
