#include "rafAtomicFiles.h"

#include "rafStoreError.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <system_error>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace raf
{
namespace files
{
namespace
{
std::string errorText(int error)
{
  return std::strerror(error);
}

void writeAll(const std::string& path, const std::uint8_t* data, std::size_t size)
{
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0)
  {
    storeFail(path + ": cannot create it: " + errorText(errno));
  }
  std::size_t done = 0;
  while (done < size)
  {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    if (n <= 0)
    {
      const int error = errno;
      ::close(fd);
      ::unlink(path.c_str());
      storeFail(path + ": cannot write it: " + errorText(error));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0)
  {
    const int error = errno;
    ::unlink(path.c_str());
    storeFail(path + ": cannot flush it to disk: " + errorText(error));
  }
}
}

std::string randomToken()
{
  static thread_local std::mt19937_64 rng(std::random_device{}() ^
    (static_cast<std::uint64_t>(::getpid()) << 32));
  char buf[16];
  std::snprintf(buf, sizeof buf, "%012llx",
    static_cast<unsigned long long>(rng() & 0xffffffffffffULL));
  return buf;
}

void writeNewFile(const std::string& path, const std::vector<std::uint8_t>& data)
{
  writeAll(path, data.data(), data.size());
}

void writeNewFile(const std::string& path, const std::string& text)
{
  writeAll(path, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

void replaceFile(const std::string& path, const std::string& text)
{
  const std::filesystem::path p(path);
  const std::filesystem::path dir = p.parent_path().empty() ? "." : p.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
  {
    storeFail(path + ": cannot write, directory " + dir.string() + " does not exist");
  }
  const std::string tmp = (dir / ("." + p.filename().string() + "." + randomToken() + ".tmp")).string();
  writeNewFile(tmp, text);
  if (::rename(tmp.c_str(), path.c_str()) != 0)
  {
    const int error = errno;
    ::unlink(tmp.c_str());
    storeFail(path + ": cannot replace it: " + errorText(error));
  }
  syncDirectory(dir.string());
}

void syncDirectory(const std::string& directory)
{
  const int fd = ::open(directory.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
  {
    return;
  }
  ::fsync(fd);
  ::close(fd);
}

void makeDirectory(const std::string& path, const std::string& what)
{
  if (::mkdir(path.c_str(), 0777) != 0)
  {
    storeFail(what + ": cannot create the directory " + path + ": " + errorText(errno));
  }
}

void renamePath(const std::string& from, const std::string& to, const std::string& what)
{
  if (::rename(from.c_str(), to.c_str()) != 0)
  {
    storeFail(what + ": cannot rename " + from + " to " + to + ": " + errorText(errno));
  }
}

void removeTree(const std::string& path) noexcept
{
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

DirectoryLock::DirectoryLock(const std::string& directory)
{
  this->Fd = ::open(directory.c_str(), O_RDONLY | O_CLOEXEC);
  if (this->Fd < 0)
  {
    storeFail(directory + ": cannot open it to lock it: " + errorText(errno));
  }
  while (::flock(this->Fd, LOCK_EX) != 0)
  {
    if (errno != EINTR)
    {
      const int error = errno;
      ::close(this->Fd);
      storeFail(directory + ": cannot lock it: " + errorText(error));
    }
  }
}

DirectoryLock::~DirectoryLock()
{
  if (this->Fd >= 0)
  {
    ::close(this->Fd); // closing releases the lock
  }
}
}
}
