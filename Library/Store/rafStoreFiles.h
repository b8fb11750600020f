/**
 * Opening the files a store names, under the reader contract of docs/format.md ("Reading
 * hostile stores"); the C++ twin of Python/raf/storefiles.py.
 *
 * A store is untrusted input. Every file it names is opened relative to a directory the reader
 * already trusts (the store or entry directory the user gave, or an entry directory reached from
 * it) one path component at a time with openat(O_NOFOLLOW), and must be a regular file: a link
 * (even one that stays inside the store), a FIFO, a device or a socket is refused before it is
 * read (fstatat without following links), and the descriptor is checked again with fstat, so a
 * store can neither make the reader open files outside it nor hang it on a pipe nor feed it
 * /dev/zero. Reads are bounded by the size fstat reported and by the caller's limit. Every
 * failure is a raf::StoreError naming the file, with the same words as the Python package.
 */
#ifndef rafStoreFiles_h
#define rafStoreFiles_h

#include "rafPng.h"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace raf
{
namespace files
{
/// A regular file of a store, open for reading (closed by the destructor).
class StoreFile
{
public:
  /// Opens `directory`/`relative` ('/'-separated, no empty, "." or ".." component). `where`
  /// prefixes the messages ("ENTRY/meta.json (entry ...): arrays.attenuation"); "" for none.
  StoreFile(const std::string& directory, const std::string& relative, const std::string& where);
  ~StoreFile();
  StoreFile(const StoreFile&) = delete;
  StoreFile& operator=(const StoreFile&) = delete;

  /// The size fstat reported when the file was opened.
  std::uintmax_t size() const { return this->Size; }
  const std::string& path() const { return this->Path; }
  /// Reads up to `count` bytes into `out`; returns how many were read (less only at the end).
  std::size_t read(void* out, std::size_t count);
  /// The whole file; StoreError when it is larger than `limit` or changes while it is read.
  std::vector<std::uint8_t> readAll(std::uintmax_t limit = std::numeric_limits<std::uintmax_t>::max());

private:
  int Fd = -1;
  std::uintmax_t Size = 0;
  std::string Path;
  std::string Where;
};

/// The size of regular file `directory`/`relative`.
std::uintmax_t fileSize(
  const std::string& directory, const std::string& relative, const std::string& where);
/// The bytes of regular file `directory`/`relative` (refused when larger than `limit`).
std::vector<std::uint8_t> readBytes(const std::string& directory, const std::string& relative,
  const std::string& where, std::uintmax_t limit = std::numeric_limits<std::uintmax_t>::max());
/// Refuses unless `directory`/`relative` is a directory reached without symbolic links.
void checkDirectory(
  const std::string& directory, const std::string& relative, const std::string& where);
/// The header of PNG file `directory`/`relative` from its first 33 bytes; refused when it
/// claims more image data than the file can hold (layout::PngMaxRatio times its size).
PngHeader pngHeader(
  const std::string& directory, const std::string& relative, const std::string& where);
/// The header of a code plane of png-light / png-depth, `directory`/`relative`: refused unless
/// it is an 8-bit gray PNG `width` wide and `height` high, or 2 * `height` when its codes need a
/// second byte (the high bytes below the low ones).
PngHeader codePlaneHeader(const std::string& directory, const std::string& relative,
  const std::string& where, std::uint32_t width, std::uint32_t height);
/// Image bytes a PNG header claims: height * (1 + width * bytes per pixel).
std::uintmax_t pngRawBytes(const PngHeader& h);
/// (directory, name) of a path given by the user.
std::pair<std::string, std::string> splitPath(const std::string& path);
}
}

#endif
