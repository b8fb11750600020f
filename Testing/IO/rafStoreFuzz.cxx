// A deterministic mutation fuzzer for the C++ store reader (Library/Store), run by CTest over the
// hostile corpus (Testing/data/hostile/make_hostile.py):
//
//   rafStoreFuzz CORPUS SCRATCH [--iterations N] [--seed S] [--case-seconds T]
//
// Every case of CORPUS/manifest.json made of regular files only is copied to SCRATCH once. Each
// iteration picks a case and one of its files (seeded std::mt19937, so a run is reproducible
// from its seed), damages it (bit flips, truncation, appended or repeated bytes, a JSON number
// swapped for an extreme one, a PNG chunk damaged with its CRC fixed), reads the whole store as
// `rafStoreTool check` does (open, decode every array and ground truth), restores the file and
// counts the outcome. A raf::StoreError is a refusal and any value read back must have its
// stated size; any other exception is a failure (reported, exit status 1); a crash is a signal
// that fails the CTest test; a read that takes longer than T seconds is a hang (a watchdog
// alarm reports it and exits with status 3). The last line is the tally, for docs/robustness.md.
#include "rafStoreError.h"
#include "rafStoreReader.h"

#include <zlib.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
char CurrentCase[512] = "";

void onAlarm(int)
{
  const char msg[] = "rafStoreFuzz: HANG: reading took longer than the case limit: ";
  (void)!::write(2, msg, sizeof msg - 1);
  (void)!::write(2, CurrentCase, std::strlen(CurrentCase));
  (void)!::write(2, "\n", 1);
  ::_exit(3);
}

std::vector<std::uint8_t> readFile(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  return { std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>() };
}

void writeFile(const fs::path& p, const std::vector<std::uint8_t>& data)
{
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
}

/// True when the tree holds only directories and regular files, at most `limit` bytes in all.
bool plainTree(const fs::path& root, std::uintmax_t limit)
{
  std::uintmax_t total = 0;
  std::error_code ec;
  if (fs::is_symlink(root, ec) || !fs::is_directory(root, ec))
  {
    return false;
  }
  for (auto it = fs::recursive_directory_iterator(root, ec); it != fs::recursive_directory_iterator();
       it.increment(ec))
  {
    const auto st = it->symlink_status(ec);
    if (fs::is_directory(st))
    {
      continue;
    }
    if (!fs::is_regular_file(st))
    {
      return false;
    }
    total += it->file_size(ec);
  }
  return total <= limit;
}

std::vector<std::uint8_t> fixChunk(std::vector<std::uint8_t> d, std::mt19937& rng)
{
  std::vector<std::pair<std::size_t, std::size_t>> chunks;
  std::size_t pos = 8;
  while (pos + 12 <= d.size())
  {
    const std::size_t len = (std::size_t(d[pos]) << 24) | (std::size_t(d[pos + 1]) << 16) |
      (std::size_t(d[pos + 2]) << 8) | std::size_t(d[pos + 3]);
    if (pos + 12 + len > d.size())
    {
      break;
    }
    chunks.emplace_back(pos, len);
    pos += 12 + len;
  }
  if (chunks.empty())
  {
    return d;
  }
  const auto [start, len] = chunks[rng() % chunks.size()];
  for (int f = 0, n = 1 + static_cast<int>(rng() % 4); f < n; ++f)
  {
    const std::size_t i = start + 4 + rng() % (4 + std::max<std::size_t>(len, 1));
    if (i < start + 8 + len)
    {
      d[i] = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0xff : d[i] ^ (1u << (rng() % 8)));
    }
  }
  const uLong crc = crc32(0L, d.data() + start + 4, static_cast<uInt>(4 + len));
  for (int b = 0; b < 4; ++b)
  {
    d[start + 8 + len + b] = static_cast<std::uint8_t>(crc >> (24 - 8 * b));
  }
  return d;
}

std::vector<std::uint8_t> swapNumber(std::vector<std::uint8_t> d, std::mt19937& rng)
{
  static const char* extremes[] = { "0", "-1", "1e400", "4294967296", "2147483648", "65537",
    "18446744073709551616", "1.5", "-0", "1e-400", "268435456", "[]", "{}", "null", "true",
    "\"x\"", "9999999999999999999999" };
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < d.size(); ++i)
  {
    if ((d[i] >= '0' && d[i] <= '9') && (i == 0 || !(d[i - 1] >= '0' && d[i - 1] <= '9')))
    {
      starts.push_back(i);
    }
  }
  if (starts.empty())
  {
    return d;
  }
  std::size_t a = starts[rng() % starts.size()], b = a;
  while (b < d.size() && ((d[b] >= '0' && d[b] <= '9') || d[b] == '.' || d[b] == 'e' || d[b] == '-'))
  {
    ++b;
  }
  const std::string x = extremes[rng() % (sizeof extremes / sizeof *extremes)];
  d.erase(d.begin() + static_cast<std::ptrdiff_t>(a), d.begin() + static_cast<std::ptrdiff_t>(b));
  d.insert(d.begin() + static_cast<std::ptrdiff_t>(a), x.begin(), x.end());
  return d;
}

std::vector<std::uint8_t> mutate(std::vector<std::uint8_t> d, const std::string& name, std::mt19937& rng)
{
  const bool png = name.size() > 4 && name.compare(name.size() - 4, 4, ".png") == 0;
  const bool json = name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0;
  switch (rng() % 6)
  {
    case 0:
      d.resize(d.empty() ? 0 : rng() % (d.size() + 1));
      return d;
    case 1:
      for (int i = 0, n = 1 + static_cast<int>(rng() % 64); i < n; ++i)
      {
        d.push_back(static_cast<std::uint8_t>(rng()));
      }
      return d;
    case 2:
      if (png)
      {
        return fixChunk(std::move(d), rng);
      }
      if (json)
      {
        return swapNumber(std::move(d), rng);
      }
      break;
    case 3:
      if (!d.empty())
      {
        const std::size_t a = rng() % d.size(), n = 1 + rng() % std::min<std::size_t>(d.size() - a, 256);
        std::vector<std::uint8_t> piece(d.begin() + static_cast<std::ptrdiff_t>(a),
          d.begin() + static_cast<std::ptrdiff_t>(a + n));
        for (int r = 0, reps = 1 + static_cast<int>(rng() % 8); r < reps; ++r)
        {
          d.insert(d.begin() + static_cast<std::ptrdiff_t>(a), piece.begin(), piece.end());
        }
      }
      return d;
    default:
      break;
  }
  for (int f = 0, n = 1 + static_cast<int>(rng() % 8); f < n && !d.empty(); ++f)
  {
    d[rng() % d.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
  }
  return d;
}

/// 0: read cleanly, 1: StoreError, 2: another exception (printed).
int readAll(const std::string& store)
{
  try
  {
    const raf::StoreReader r(store);
    for (const auto& e : r.entries())
    {
      for (const auto& name : e.arrayNames())
      {
        std::size_t n = 1;
        for (auto s : e.arrayShape(name))
        {
          n *= static_cast<std::size_t>(s);
        }
        if (e.readArray(name).size() != n)
        {
          std::cerr << "rafStoreFuzz: " << store << ": " << name << " read back the wrong size\n";
          return 2;
        }
      }
      if (e.hasGroundTruth())
      {
        e.readGroundTruth();
      }
    }
    return 0;
  }
  catch (const raf::StoreError&)
  {
    return 1;
  }
  catch (const std::exception& ex)
  {
    std::cerr << "rafStoreFuzz: " << store << ": not a StoreError: " << ex.what() << "\n";
    return 2;
  }
}
}

int main(int argc, char** argv)
{
  if (argc < 3)
  {
    std::cerr << "usage: rafStoreFuzz CORPUS SCRATCH [--iterations N] [--seed S] [--case-seconds T]\n";
    return 2;
  }
  const fs::path corpus = argv[1], scratch = argv[2];
  long iterations = 3000;
  unsigned seed = 20261215;
  unsigned caseSeconds = 10;
  for (int i = 3; i + 1 < argc; i += 2)
  {
    const std::string opt = argv[i];
    if (opt == "--iterations")
    {
      iterations = std::atol(argv[i + 1]);
    }
    else if (opt == "--seed")
    {
      seed = static_cast<unsigned>(std::atol(argv[i + 1]));
    }
    else if (opt == "--case-seconds")
    {
      caseSeconds = static_cast<unsigned>(std::atol(argv[i + 1]));
    }
  }
  std::signal(SIGALRM, onAlarm);
  raf::Json manifest;
  {
    std::ifstream in(corpus / "manifest.json");
    manifest = raf::Json::parse(in);
  }
  std::error_code ec;
  fs::remove_all(scratch, ec);
  fs::create_directories(scratch);
  struct Case
  {
    std::string name;
    fs::path path;
    std::vector<fs::path> files;
    bool valid;
  };
  std::vector<Case> cases;
  for (const auto& c : manifest)
  {
    const std::string name = c["name"].get<std::string>();
    const fs::path src = corpus / name;
    if (!plainTree(src, 1u << 20))
    {
      continue;
    }
    Case k{ name, scratch / name, {}, c["decision"] == "accept" };
    fs::copy(src, k.path, fs::copy_options::recursive);
    for (const auto& e : fs::recursive_directory_iterator(k.path))
    {
      if (e.is_regular_file())
      {
        k.files.push_back(e.path());
      }
    }
    std::sort(k.files.begin(), k.files.end());
    if (!k.files.empty())
    {
      cases.push_back(std::move(k));
    }
  }
  // Three mutations in four start from a store that reads cleanly, so that most reach past the
  // first check; the others damage the hostile cases further.
  std::vector<std::size_t> valid, hostile;
  for (std::size_t i = 0; i < cases.size(); ++i)
  {
    (cases[i].valid ? valid : hostile).push_back(i);
  }
  std::mt19937 rng(seed);
  long tried = 0, refused = 0, accepted = 0, escaped = 0;
  for (long i = 0; i < iterations && !cases.empty(); ++i)
  {
    const std::vector<std::size_t>& pool = (rng() % 4 != 0 && !valid.empty()) || hostile.empty()
      ? valid
      : hostile;
    const Case& k = cases[pool[rng() % pool.size()]];
    const fs::path& file = k.files[rng() % k.files.size()];
    const auto original = readFile(file);
    writeFile(file, mutate(original, file.filename().string(), rng));
    std::snprintf(CurrentCase, sizeof CurrentCase, "iteration %ld, %s", i, file.string().c_str());
    ::alarm(caseSeconds);
    const int outcome = readAll(k.path.string());
    ::alarm(0);
    writeFile(file, original);
    ++tried;
    refused += outcome == 1;
    accepted += outcome == 0;
    escaped += outcome == 2;
  }
  std::cout << "rafStoreFuzz: seed " << seed << ", " << cases.size() << " corpus stores, " << tried
            << " cases tried, " << refused << " refusals, " << accepted << " read cleanly, "
            << escaped << " other exceptions, 0 crashes, 0 hangs\n";
  fs::remove_all(scratch, ec);
  return escaped ? 1 : 0;
}
