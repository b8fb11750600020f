/**
 * Writing RAF stores (docs/format.md) atomically, and only from validated data, without VTK; the
 * C++ twin of Python/raf/writer/ (the two write the same files for the same data, up to the
 * bytes zlib chooses inside PNGs).
 *
 *     raf::EntryData e;
 *     e.timeStep = 3; e.time = 0.3; e.view = 0;
 *     e.arrays = { W, H, N, F, T };          // row 0 at the top, (y, x, k) order
 *     e.meta.range = { s0, s1 };             // the one required metadata key
 *     e.meta.camera = camera; e.meta.array = "density"; ...
 *     raf::appendEntry("out.raf", e, { "png16" });        // creates the store if missing
 *     raf::writeStore("new.raf", { e1, e2 }, { "kde", {{"estimates", 8}} }, true);
 *
 * Every argument is checked before anything is created (array sizes, NaN and infinities, +inf
 * allowed in optical depth only, metadata types, encoding parameters), and every entry is encoded
 * completely in memory before its directory appears; bad data throws std::invalid_argument
 * naming the entry and the key, and leaves nothing behind. File-system failures and an existing
 * target throw raf::StoreError.
 *
 * Publishing is by rename(2): a new store is built in the sibling `.NAME.partial-<random>` and
 * renamed to NAME when complete; an appended entry is written to `.DIR.partial-<random>` inside
 * the store, renamed to its final name, then raf.json and data.csv are replaced through
 * temporary files. A crash at any point leaves raf.json listing complete entries only. Appends
 * from several processes (C++ or Python) are serialised by flock on the store directory.
 */
#ifndef rafStoreWriter_h
#define rafStoreWriter_h

#include "rafStoreError.h"
#include "rafStoreTypes.h"

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace raf
{
/// "raf-cxx <version>", the default `generator` of entries written here.
std::string defaultGenerator();

/// Checks `entry` and `encoding` as the writers do, without writing anything; throws
/// std::invalid_argument naming the entry ("entry (time step 3, view 0): ...") and the key.
void validateEntry(const EntryData& entry, const Encoding& encoding = {});

/// The meta.json document `entry` gets in `encoding` (validating first): for inspection and
/// tests; the writers build the same document.
Json entryMetadata(const EntryData& entry, const Encoding& encoding = {});

/// Builds a new store entry by entry, published atomically at commit().
class StoreWriter
{
public:
  /// Prepares a store at `path`, which must not exist unless it is a RAF store and `overwrite`
  /// is set (then the old store is replaced at commit: a reader sees the old store or the new
  /// one, never a mixture; a path that exists and is not a store is never replaced).
  /// `encoding` is that of every entry added. Creates the hidden `.NAME.partial-<random>`.
  explicit StoreWriter(const std::string& path, bool overwrite = false, Encoding encoding = {});
  /// Aborts unless commit() succeeded.
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  /// Validates, encodes and writes one entry into the hidden store; each (time step, view) once.
  /// Returns the entry's directory name. A failed add leaves the writer usable.
  std::string add(const EntryData& entry);
  /// Writes raf.json and data.csv and renames the store to its path.
  void commit();
  /// Removes everything written so far; the path is left as it was.
  void abort() noexcept;

  const std::string& path() const { return this->Path; }

private:
  std::string Path;
  std::string Temporary;
  bool Overwrite = false;
  bool Open = false;
  Encoding Enc;
  std::map<std::pair<int, int>, Json> Records;
};

/// Writes a new store at `path` holding `entries`, every one validated before anything is
/// created, atomically (see StoreWriter for `overwrite`).
void writeStore(const std::string& path, const std::vector<EntryData>& entries,
  const Encoding& encoding = {}, bool overwrite = false);

/// Adds `entry` to the store at `storePath` atomically, creating an empty store first when the
/// path does not exist; refuses a path that is not a store and a (time step, view) the store
/// already lists. Returns the path of the new entry's directory, `storePath`/t{step:06d}_v{view:03d}
/// (relative when `storePath` is).
std::string appendEntry(
  const std::string& storePath, const EntryData& entry, const Encoding& encoding = {});
}

#endif
