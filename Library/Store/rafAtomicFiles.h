/**
 * File-system steps that let a reader never see half a store (docs/format.md, "Writing
 * atomically"): files are written complete under a temporary name, flushed, and published with
 * rename(2), the one atomic operation POSIX file systems offer; the same scheme as
 * Python/raf/atomic.py and raf.writer, so stores written from C++ and from Python can be mixed,
 * and appends from both lock each other out (flock on the store directory).
 */
#ifndef rafAtomicFiles_h
#define rafAtomicFiles_h

#include <cstdint>
#include <string>
#include <vector>

namespace raf
{
namespace files
{
/// 12 random hexadecimal digits, for temporary names.
std::string randomToken();

/// Creates `path`, which must not exist, holding `data`, flushed to disk (StoreError on failure).
void writeNewFile(const std::string& path, const std::vector<std::uint8_t>& data);
void writeNewFile(const std::string& path, const std::string& text);

/// Replaces (or creates) `path` atomically: `.NAME.<random>.tmp` beside it, fsync, rename.
/// On failure the temporary file is removed and `path` is left as it was.
void replaceFile(const std::string& path, const std::string& text);

/// Makes the renames inside `directory` durable (ignores directories that cannot be opened).
void syncDirectory(const std::string& directory);

/// Creates directory `path`, which must not exist (StoreError naming `what` on failure).
void makeDirectory(const std::string& path, const std::string& what);

/// Renames `from` to `to` (StoreError naming `what`).
void renamePath(const std::string& from, const std::string& to, const std::string& what);

/// Removes `path` and everything below it; never throws (a cleanup step).
void removeTree(const std::string& path) noexcept;

/// Partial writes of dead writers (docs/format.md, "Writing atomically"; the twin of
/// Python/raf/partials.py): a writer records itself in each `.NAME.partial-<random>` directory
/// it creates (file `.writer`: {"pid", "host", "start"}), removes the record just before the
/// rename, and removes the partial directories whose writer is dead: same host and no process
/// of that pid and start time, or no record and unchanged for an hour. Another host's or a live
/// writer's directory is never touched.
void markWriter(const std::string& partialDirectory);
void unmarkWriter(const std::string& partialDirectory) noexcept;
/// Removes the stale partial directories in `directory` (of `name` only, when not empty);
/// returns how many. Never throws: a later run tries again.
int removeStalePartials(const std::string& directory, const std::string& name = "") noexcept;

/// An exclusive flock(2) on a directory for as long as the object lives (POSIX; the same lock
/// Python's fcntl.flock takes), so that two processes appending to one store do not lose each
/// other's index update.
class DirectoryLock
{
public:
  explicit DirectoryLock(const std::string& directory);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

private:
  int Fd = -1;
};
}
}

#endif
