#include "rafPng.h"

#include "rafStoreError.h"

#include <png.h>
#include <zlib.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

namespace raf
{
namespace
{
const std::uint8_t Signature[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };

std::uint32_t bigEndian32(const std::uint8_t* p)
{
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
    std::uint32_t(p[3]);
}

/// What libpng's callbacks share with their caller. Plain data only: libpng leaves its callbacks
/// through longjmp, which must not skip any C++ destructor.
struct PngIo
{
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::size_t pos = 0;
  std::vector<std::uint8_t>* out = nullptr;
  char message[256] = { 0 };
};

void onError(png_structp png, png_const_charp message)
{
  auto* io = static_cast<PngIo*>(png_get_error_ptr(png));
  std::snprintf(io->message, sizeof io->message, "%s", message ? message : "libpng error");
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp)
{
  // Warnings (an unknown ancillary chunk, say) do not make a plane wrong; errors are errors.
}

void readData(png_structp png, png_bytep dst, png_size_t n)
{
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  if (n > io->size - io->pos)
  {
    png_error(png, "truncated PNG (the file ends inside a chunk)");
  }
  std::memcpy(dst, io->data + io->pos, n);
  io->pos += n;
}

void writeData(png_structp png, png_bytep src, png_size_t n)
{
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  bool failed = false;
  try
  {
    io->out->insert(io->out->end(), src, src + n);
  }
  catch (...)
  {
    failed = true;
  }
  if (failed)
  {
    png_error(png, "out of memory");
  }
}

void flushData(png_structp) {}

/// Decodes the rows of a PNG whose header was checked into `pixels` (height rows of `stride`
/// bytes). Only plain locals live here, so libpng's longjmp skips nothing.
bool decodeRows(PngIo* io, std::uint8_t* pixels, std::size_t stride, std::uint32_t height)
{
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, io, onError, onWarning);
  if (!png)
  {
    std::snprintf(io->message, sizeof io->message, "libpng cannot start (out of memory)");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info)
  {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(io->message, sizeof io->message, "libpng cannot start (out of memory)");
    return false;
  }
  if (setjmp(png_jmpbuf(png)))
  {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, io, readData);
  // Every CRC error is an error, and so is every "benign" one (extra or missing image data,
  // too many IDATs): the Python reader refuses all of them too.
  png_set_crc_action(png, PNG_CRC_ERROR_QUIT, PNG_CRC_ERROR_QUIT);
  png_set_benign_errors(png, 0);
  png_read_info(png, info);
  if (png_get_rowbytes(png, info) != stride || png_get_image_height(png, info) != height ||
    png_get_interlace_type(png, info) != PNG_INTERLACE_NONE)
  {
    png_error(png, "the image changed between reading its header and its data");
  }
  for (std::uint32_t y = 0; y < height; ++y)
  {
    png_read_row(png, pixels + stride * y, nullptr);
  }
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

bool encodeRows(PngIo* io, const std::uint8_t* rows, std::size_t stride, int width, int height,
  int bits, int colorType, int level)
{
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, io, onError, onWarning);
  if (!png)
  {
    std::snprintf(io->message, sizeof io->message, "libpng cannot start (out of memory)");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info)
  {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(io->message, sizeof io->message, "libpng cannot start (out of memory)");
    return false;
  }
  if (setjmp(png_jmpbuf(png)))
  {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, io, writeData, flushData);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bits,
    colorType, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, 0, PNG_FILTER_NONE | PNG_FILTER_SUB | PNG_FILTER_UP);
  png_set_compression_level(png, level);
  png_set_compression_strategy(png, Z_FILTERED);
  png_set_compression_window_bits(png, 15);
  png_set_compression_mem_level(png, 9);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y)
  {
    png_write_row(png, rows + stride * static_cast<std::size_t>(y));
  }
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

std::vector<std::uint8_t> encode(const std::uint8_t* rows, std::size_t stride, int width,
  int height, int bits, int colorType, int level)
{
  if (width < 1 || height < 1 || (bits != 8 && bits != 16) || level < 0 || level > 9)
  {
    throw std::invalid_argument("PNG encoder: bad image " + std::to_string(width) + "x" +
      std::to_string(height) + ", " + std::to_string(bits) + " bits, level " +
      std::to_string(level));
  }
  std::vector<std::uint8_t> out;
  PngIo io;
  io.out = &out;
  if (!encodeRows(&io, rows, stride, width, height, bits, colorType, level))
  {
    throw StoreError(std::string("PNG encoder: ") + io.message);
  }
  return out;
}
}

PngHeader parsePngHeader(const std::uint8_t* data, std::size_t size, const std::string& where)
{
  if (size < 8 || std::memcmp(data, Signature, 8) != 0)
  {
    storeFail(where + ": not a PNG file (bad signature)");
  }
  if (size < 33)
  {
    storeFail(where + ": truncated PNG (no complete IHDR chunk)");
  }
  if (bigEndian32(data + 8) != 13 || std::memcmp(data + 12, "IHDR", 4) != 0)
  {
    storeFail(where + ": corrupt PNG (first chunk is not a 13-byte IHDR)");
  }
  if (crc32(0L, data + 12, 17) != bigEndian32(data + 29))
  {
    storeFail(where + ": corrupt PNG (CRC mismatch in chunk 'IHDR' at byte 8)");
  }
  PngHeader h;
  h.width = bigEndian32(data + 16);
  h.height = bigEndian32(data + 20);
  h.bitDepth = data[24];
  h.colorType = data[25];
  const int compression = data[26], filter = data[27], interlace = data[28];
  const bool wide = h.colorType == 0 || h.colorType == 2 || h.colorType == 4 || h.colorType == 6;
  if (!wide && h.colorType != 3)
  {
    storeFail(
      where + ": corrupt PNG (colour type " + std::to_string(h.colorType) + " does not exist)");
  }
  if (!(h.bitDepth == 8 || (wide && h.bitDepth == 16)))
  {
    storeFail(where + ": PNGs of colour type " + std::to_string(h.colorType) + " and bit depth " +
      std::to_string(h.bitDepth) + " are not supported");
  }
  if (compression != 0 || filter != 0)
  {
    storeFail(where + ": corrupt PNG (unknown compression " + std::to_string(compression) +
      " or filter method " + std::to_string(filter) + ")");
  }
  if (interlace == 1)
  {
    storeFail(where + ": interlaced (Adam7) PNGs are not supported; save it without interlacing");
  }
  if (interlace != 0)
  {
    storeFail(
      where + ": corrupt PNG (interlace method " + std::to_string(interlace) + " does not exist)");
  }
  if (h.width == 0 || h.height == 0 || h.width >= (1u << 31) || h.height >= (1u << 31))
  {
    storeFail(where + ": corrupt PNG (size " + std::to_string(h.width) + "x" +
      std::to_string(h.height) + ")");
  }
  return h;
}

PngHeader readPngHeader(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    storeFail(path + ": file not found or not readable");
  }
  std::uint8_t data[33];
  in.read(reinterpret_cast<char*>(data), sizeof data);
  return parsePngHeader(data, static_cast<std::size_t>(in.gcount()), path);
}

std::vector<std::uint8_t> readFileBytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    storeFail(path + ": file not found or not readable");
  }
  std::vector<std::uint8_t> data(
    (std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad())
  {
    storeFail(path + ": cannot read it");
  }
  return data;
}

std::vector<std::uint16_t> decodeGrayPng(
  const std::vector<std::uint8_t>& file, int width, int height, int bits, const std::string& where)
{
  const PngHeader h = parsePngHeader(file.data(), file.size(), where);
  if (h.colorType != 0 || h.bitDepth != bits)
  {
    storeFail(where + ": must be a " + std::to_string(bits) + "-bit gray PNG, it is " +
      std::to_string(h.bitDepth) + "-bit of colour type " + std::to_string(h.colorType));
  }
  if (h.width != static_cast<std::uint32_t>(width) || h.height != static_cast<std::uint32_t>(height))
  {
    storeFail(where + ": is " + std::to_string(h.width) + "x" + std::to_string(h.height) +
      ", but the entry's size is " + std::to_string(width) + "x" + std::to_string(height));
  }
  const std::size_t stride = static_cast<std::size_t>(width) * static_cast<std::size_t>(bits / 8);
  const std::uint64_t raw = static_cast<std::uint64_t>(height) * (1 + stride);
  if (raw > 1032 * static_cast<std::uint64_t>(file.size()))
  {
    storeFail(where + ": corrupt PNG (its header claims " + std::to_string(width) + "x" +
      std::to_string(height) + " pixels, " + std::to_string(raw) +
      " bytes of image data, more than its " + std::to_string(file.size()) + " bytes can hold)");
  }
  std::vector<std::uint8_t> pixels(stride * static_cast<std::size_t>(height));
  PngIo io;
  io.data = file.data();
  io.size = file.size();
  if (!decodeRows(&io, pixels.data(), stride, h.height))
  {
    storeFail(where + ": corrupt or truncated PNG (" + io.message + ")");
  }
  std::vector<std::uint16_t> codes(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  if (bits == 16)
  {
    for (std::size_t i = 0; i < codes.size(); ++i)
    {
      codes[i] = static_cast<std::uint16_t>((pixels[2 * i] << 8) | pixels[2 * i + 1]);
    }
  }
  else
  {
    std::copy(pixels.begin(), pixels.end(), codes.begin());
  }
  return codes;
}

std::vector<std::uint8_t> encodeGrayPng(
  const std::uint16_t* codes, int width, int height, int bits, int level)
{
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (bits == 16)
  {
    std::vector<std::uint8_t> rows(2 * n);
    for (std::size_t i = 0; i < n; ++i)
    {
      rows[2 * i] = static_cast<std::uint8_t>(codes[i] >> 8); // PNG samples are big-endian
      rows[2 * i + 1] = static_cast<std::uint8_t>(codes[i] & 0xff);
    }
    return encode(rows.data(), 2 * static_cast<std::size_t>(width), width, height, 16,
      PNG_COLOR_TYPE_GRAY, level);
  }
  std::vector<std::uint8_t> rows(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    rows[i] = static_cast<std::uint8_t>(codes[i]);
  }
  return encode(
    rows.data(), static_cast<std::size_t>(width), width, height, 8, PNG_COLOR_TYPE_GRAY, level);
}

std::vector<std::uint8_t> encodeRgb8Png(const std::uint8_t* rgb, int width, int height, int level)
{
  return encode(
    rgb, 3 * static_cast<std::size_t>(width), width, height, 8, PNG_COLOR_TYPE_RGB, level);
}
}
