#include "rafStoreFiles.h"

#include "rafStoreError.h"
#include "rafStoreLayout.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <new>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace raf
{
namespace files
{
namespace
{
std::string prefix(const std::string& where)
{
  return where.empty() ? std::string() : where + ": ";
}

std::string kind(mode_t mode)
{
  if (S_ISLNK(mode))
  {
    return "a symbolic link (stores may not hold links)";
  }
  if (S_ISDIR(mode))
  {
    return "a directory";
  }
  if (S_ISFIFO(mode))
  {
    return "a FIFO";
  }
  if (S_ISCHR(mode) || S_ISBLK(mode))
  {
    return "a device";
  }
  if (S_ISSOCK(mode))
  {
    return "a socket";
  }
  return "not a regular file";
}

[[noreturn]] void failErrno(const std::string& where, const std::string& path, int err)
{
  if (err == ENOENT)
  {
    if (where.empty())
    {
      storeFail(path + ": file not found");
    }
    storeFail(where + ": names " + path + ", which does not exist");
  }
  storeFail(prefix(where) + path + ": cannot open: " + std::strerror(err));
}

std::vector<std::string> components(const std::string& relative, const std::string& where)
{
  std::vector<std::string> parts;
  std::size_t start = 0;
  bool ok = !relative.empty() && relative.find('\0') == std::string::npos;
  while (ok && start <= relative.size())
  {
    const auto end = std::min(relative.find('/', start), relative.size());
    parts.push_back(relative.substr(start, end - start));
    ok = !parts.back().empty() && parts.back() != "." && parts.back() != "..";
    start = end + 1;
  }
  if (!ok)
  {
    storeFail(prefix(where) + "'" + relative + "' is not a plain relative path");
  }
  return parts;
}

std::string joined(const std::string& directory, const std::vector<std::string>& parts,
  std::size_t count)
{
  std::filesystem::path p(directory);
  for (std::size_t i = 0; i < count; ++i)
  {
    p /= parts[i];
  }
  return p.string();
}

/// A descriptor of directory/parts[0]/.../parts[count-1], each component a real directory.
int walk(const std::string& directory, const std::vector<std::string>& parts, std::size_t count,
  const std::string& where)
{
  int dfd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0)
  {
    failErrno(where, directory, errno);
  }
  for (std::size_t i = 0; i < count; ++i)
  {
    const std::string sub = joined(directory, parts, i + 1);
    struct stat st;
    if (::fstatat(dfd, parts[i].c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0)
    {
      const int err = errno;
      ::close(dfd);
      failErrno(where, sub, err);
    }
    if (!S_ISDIR(st.st_mode))
    {
      ::close(dfd);
      storeFail(prefix(where) + sub + " is " + kind(st.st_mode) + ", expected a directory");
    }
    const int next = ::openat(dfd, parts[i].c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    const int err = errno;
    ::close(dfd);
    if (next < 0)
    {
      failErrno(where, sub, err);
    }
    dfd = next;
  }
  return dfd;
}
}

StoreFile::StoreFile(
  const std::string& directory, const std::string& relative, const std::string& where)
  : Where(where)
{
  const std::vector<std::string> parts = components(relative, where);
  this->Path = joined(directory, parts, parts.size());
  const int dfd = walk(directory, parts, parts.size() - 1, where);
  struct stat st;
  if (::fstatat(dfd, parts.back().c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0)
  {
    const int err = errno;
    ::close(dfd);
    failErrno(where, this->Path, err);
  }
  if (!S_ISREG(st.st_mode))
  {
    ::close(dfd);
    storeFail(prefix(where) + this->Path + " is " + kind(st.st_mode) + ", expected a regular file");
  }
  this->Fd = ::openat(dfd, parts.back().c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  const int err = errno;
  ::close(dfd);
  if (this->Fd < 0)
  {
    failErrno(where, this->Path, err);
  }
  if (::fstat(this->Fd, &st) != 0 || !S_ISREG(st.st_mode))
  {
    ::close(this->Fd);
    this->Fd = -1;
    storeFail(prefix(where) + this->Path + " is " + kind(st.st_mode) + ", expected a regular file");
  }
  this->Size = static_cast<std::uintmax_t>(st.st_size);
}

StoreFile::~StoreFile()
{
  if (this->Fd >= 0)
  {
    ::close(this->Fd);
  }
}

std::size_t StoreFile::read(void* out, std::size_t count)
{
  auto* dst = static_cast<char*>(out);
  std::size_t done = 0;
  while (done < count)
  {
    const ssize_t n = ::read(this->Fd, dst + done, std::min<std::size_t>(count - done, 1u << 24));
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    if (n < 0)
    {
      storeFail(prefix(this->Where) + this->Path + ": cannot read: " + std::strerror(errno));
    }
    if (n == 0)
    {
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  return done;
}

std::vector<std::uint8_t> StoreFile::readAll(std::uintmax_t limit)
{
  if (this->Size > limit)
  {
    storeFail(prefix(this->Where) + this->Path + " is " + std::to_string(this->Size) +
      " bytes, more than the " + std::to_string(limit) + " a store file of its kind may hold");
  }
  std::vector<std::uint8_t> data;
  try
  {
    data.resize(static_cast<std::size_t>(this->Size));
  }
  catch (const std::bad_alloc&)
  {
    storeFail(prefix(this->Where) + this->Path + ": not enough memory to read its " +
      std::to_string(this->Size) + " bytes");
  }
  const std::size_t got = this->read(data.data(), data.size());
  std::uint8_t extra;
  if (got != data.size() || this->read(&extra, 1) != 0)
  {
    storeFail(prefix(this->Where) + this->Path + " changed while it was read (" +
      std::to_string(got) + " of " + std::to_string(this->Size) + " bytes)");
  }
  return data;
}

std::uintmax_t fileSize(
  const std::string& directory, const std::string& relative, const std::string& where)
{
  return StoreFile(directory, relative, where).size();
}

std::vector<std::uint8_t> readBytes(const std::string& directory, const std::string& relative,
  const std::string& where, std::uintmax_t limit)
{
  return StoreFile(directory, relative, where).readAll(limit);
}

void checkDirectory(
  const std::string& directory, const std::string& relative, const std::string& where)
{
  const std::vector<std::string> parts = components(relative, where);
  ::close(walk(directory, parts, parts.size(), where));
}

std::uintmax_t pngRawBytes(const PngHeader& h)
{
  const std::uintmax_t channels = h.colorType == 2 ? 3 : h.colorType == 4 ? 2 : h.colorType == 6 ? 4 : 1;
  return static_cast<std::uintmax_t>(h.height) *
    (1 + static_cast<std::uintmax_t>(h.width) * channels * static_cast<std::uintmax_t>(h.bitDepth / 8));
}

PngHeader pngHeader(
  const std::string& directory, const std::string& relative, const std::string& where)
{
  StoreFile f(directory, relative, where);
  std::uint8_t data[33];
  const std::size_t got = f.read(data, sizeof data);
  const PngHeader h = parsePngHeader(data, got, f.path());
  const std::uintmax_t raw = pngRawBytes(h);
  if (raw > layout::PngMaxRatio * f.size())
  {
    storeFail(prefix(where) + f.path() + ": corrupt PNG (its header claims " +
      std::to_string(h.width) + "x" + std::to_string(h.height) + " pixels, " +
      std::to_string(raw) + " bytes of image data, more than its " + std::to_string(f.size()) +
      " bytes can hold)");
  }
  return h;
}

PngHeader codePlaneHeader(const std::string& directory, const std::string& relative,
  const std::string& where, std::uint32_t width, std::uint32_t height)
{
  const PngHeader h = pngHeader(directory, relative, where);
  if (h.colorType != 0 || h.bitDepth != 8 || h.width != width ||
    (h.height != height && h.height != 2 * height))
  {
    const std::string path = (std::filesystem::path(directory) / relative).string();
    storeFail(where + ": " + path + " must be an 8-bit gray PNG of " + std::to_string(width) +
      "x" + std::to_string(height) + " or " + std::to_string(width) + "x" +
      std::to_string(2 * height) + ", it is " + std::to_string(h.bitDepth) +
      "-bit of colour type " + std::to_string(h.colorType) + ", " + std::to_string(h.width) +
      "x" + std::to_string(h.height));
  }
  return h;
}

std::pair<std::string, std::string> splitPath(const std::string& path)
{
  const std::filesystem::path p(path);
  const std::string parent = p.parent_path().string();
  return { parent.empty() ? std::string(".") : parent, p.filename().string() };
}
}
}
