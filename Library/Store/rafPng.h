/**
 * PNG files of the RAF store with libpng: the gray planes of the compact encodings and the 8-bit
 * ground-truth image (docs/format.md, "PNG planes").
 *
 * Decoding never trusts the file: the header is checked against what the metadata promises
 * before anything is decompressed, libpng's errors (bad CRC, broken zlib stream, too little or
 * too much image data, a missing IEND) are caught through its setjmp/longjmp error handler and
 * become raf::StoreError naming the file, and the output buffer is sized from the checked header,
 * so a damaged or hostile file gives an error, never a crash or an unbounded allocation.
 *
 * Encoding uses the settings docs/format.md states: row filters None, Sub and Up chosen per row
 * by libpng's heuristic, zlib level 9 (or the given one), strategy Z_FILTERED, window 15,
 * memory level 9.
 */
#ifndef rafPng_h
#define rafPng_h

#include <cstdint>
#include <string>
#include <vector>

namespace raf
{
struct PngHeader
{
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  int bitDepth = 0;
  int colorType = 0; ///< 0 gray, 2 RGB, 3 palette, 4 gray+alpha, 6 RGBA
};

/// The header of the PNG at `path`, from its first 33 bytes (signature, IHDR and its CRC), with
/// the same validity rules as Python/raf/png.py. Throws StoreError naming the file.
PngHeader readPngHeader(const std::string& path);

/// The header of PNG bytes (at least the first 33); `where` names them in errors.
PngHeader parsePngHeader(const std::uint8_t* data, std::size_t size, const std::string& where);

/// Reads the whole file at `path` (StoreError naming it on failure).
std::vector<std::uint8_t> readFileBytes(const std::string& path);

/// The samples of a gray, non-interlaced PNG of exactly `width` x `height` and bit depth `bits`
/// (8 or 16), row 0 first. Any other header, and any damage, is a StoreError naming `where`.
std::vector<std::uint16_t> decodeGrayPng(
  const std::vector<std::uint8_t>& file, int width, int height, int bits, const std::string& where);

/// A gray PNG of `codes` (width x height, row 0 at the top; each < 2^bits), bits 8 or 16.
std::vector<std::uint8_t> encodeGrayPng(
  const std::uint16_t* codes, int width, int height, int bits, int level);

/// An 8-bit RGB PNG of `rgb` (width x height x 3 bytes, row 0 at the top).
std::vector<std::uint8_t> encodeRgb8Png(const std::uint8_t* rgb, int width, int height, int level);
}

#endif
