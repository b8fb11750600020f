#include "rafAtomicFiles.h"

#include "rafJson.h"
#include "rafStoreError.h"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <cstring>
#include <filesystem>
#include <random>
#include <system_error>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <csignal>
#include <ctime>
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

namespace
{
std::string startTime(long pid)
{
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = stat.rfind(')');
  if (!in.good() && stat.empty())
  {
    return "";
  }
  if (close == std::string::npos)
  {
    return "";
  }
  std::istringstream fields(stat.substr(close + 2));
  std::string f;
  for (int i = 0; i < 20 && (fields >> f); ++i)
  {
  }
  return fields ? f : std::string();
}

std::string hostName()
{
  char buf[256] = { 0 };
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

bool running(long pid, const std::string& start)
{
  if (pid <= 0)
  {
    return false;
  }
  const std::string now = startTime(pid);
  if (!now.empty())
  {
    return start.empty() || start == now;
  }
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

bool stale(const std::filesystem::path& partial)
{
  std::ifstream in(partial / ".writer");
  if (!in)
  {
    struct stat st;
    if (::lstat(partial.c_str(), &st) != 0)
    {
      return true;
    }
    return std::difftime(std::time(nullptr), st.st_mtime) > 3600.0;
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Json doc;
  try
  {
    doc = Json::parse(text);
  }
  catch (const std::exception&)
  {
    return false; // being written this very moment, most likely: leave it
  }
  if (!doc.is_object() || !doc.contains("host") || !doc["host"].is_string() ||
    doc["host"].get<std::string>() != hostName())
  {
    return false;
  }
  const long pid = doc.contains("pid") && doc["pid"].is_number_integer() ? doc["pid"].get<long>() : 0;
  const std::string start =
    doc.contains("start") && doc["start"].is_string() ? doc["start"].get<std::string>() : "";
  return !running(pid, start);
}
}

void markWriter(const std::string& partialDirectory)
{
  const long pid = static_cast<long>(::getpid());
  Json doc = Json::object();
  doc["pid"] = pid;
  doc["host"] = hostName();
  const std::string start = startTime(pid);
  doc["start"] = start.empty() ? Json() : Json(start);
  writeNewFile((std::filesystem::path(partialDirectory) / ".writer").string(), doc.dump());
}

void unmarkWriter(const std::string& partialDirectory) noexcept
{
  ::unlink((std::filesystem::path(partialDirectory) / ".writer").c_str());
}

int removeStalePartials(const std::string& directory, const std::string& name) noexcept
{
  int removed = 0;
  try
  {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(directory, ec))
    {
      const std::string item = e.path().filename().string();
      const auto mark = item.rfind(".partial-");
      if (item.size() < 2 || item[0] != '.' || mark == std::string::npos || mark < 2 ||
        (!name.empty() && item.substr(1, mark - 1) != name))
      {
        continue;
      }
      std::error_code sec;
      if (!std::filesystem::is_directory(std::filesystem::symlink_status(e.path(), sec)))
      {
        continue;
      }
      if (stale(e.path()))
      {
        removeTree(e.path().string());
        removed += std::filesystem::exists(e.path(), sec) ? 0 : 1;
      }
    }
  }
  catch (...)
  {
  }
  return removed;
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
