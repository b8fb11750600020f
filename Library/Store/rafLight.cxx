#include "rafLight.h"

#include "rafPng.h"
#include "rafStoreError.h"
#include "rafStoreFiles.h"
#include "rafStoreLayout.h"
#include "rafWorkers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace raf
{
namespace light
{
double knee()
{
  return std::pow(0.1, 1.0 / (1.0 - Power));
}

double curve(double x, double a, double k)
{
  x = std::max(x, 0.0);
  if (x <= k)
  {
    return std::pow(x, a);
  }
  return std::pow(k, a) + a * std::pow(k, a - 1.0) * (x - k);
}

double inverse(double y, double a, double k)
{
  y = std::max(y, 0.0);
  const double g0 = std::pow(k, a);
  if (y <= g0)
  {
    return std::pow(y, 1.0 / a);
  }
  return k + (y - g0) / (a * std::pow(k, a - 1.0));
}

Codes quantize(const float* attenuation, const float* transmittance, std::size_t pixels,
  std::size_t bins, double step)
{
  const double a = Power, k = knee();
  double largest = 0.0;
  for (std::size_t p = 0; p < pixels; ++p)
  {
    const double t = transmittance[p];
    largest = std::max(largest, t);
    for (std::size_t b = 0; b < bins; ++b)
    {
      largest = std::max(largest, static_cast<double>(attenuation[p * bins + b]) + t);
    }
  }
  Codes out;
  out.step = std::max(step, curve(largest, a, k) / MaxCode);
  const double w = out.step;
  out.t.assign(pixels, 0);
  out.f.assign(pixels * bins, 0);
  for (std::size_t p = 0; p < pixels; ++p)
  {
    const double qT =
      std::clamp(std::floor(curve(transmittance[p], a, k) / w + 0.5), 0.0, double(MaxCode));
    out.t[p] = static_cast<std::uint16_t>(qT);
    const double that = inverse(qT * w, a, k), base = qT * w;
    for (std::size_t b = 0; b < bins; ++b)
    {
      const double f = attenuation[p * bins + b];
      if (!(f > 0))
      {
        continue;
      }
      const double q = std::floor((curve(f + that, a, k) - base) / w + 0.5);
      out.f[p * bins + b] = static_cast<std::uint16_t>(std::clamp(q, 0.0, MaxCode - qT));
    }
  }
  return out;
}

double decodeF(std::uint16_t q, std::uint16_t qT, double step, double a, double k)
{
  if (q == 0)
  {
    return 0.0;
  }
  const double t = static_cast<double>(qT);
  return std::max(inverse((t + q) * step, a, k) - inverse(t * step, a, k), 0.0);
}

double decodeT(std::uint16_t qT, double step, double a, double k)
{
  return inverse(static_cast<double>(qT) * step, a, k);
}

std::vector<std::uint8_t> planePng(
  const std::vector<std::uint16_t>& codes, int width, int height, int level)
{
  const std::size_t n = codes.size();
  const bool wide = std::any_of(codes.begin(), codes.end(), [](std::uint16_t c) { return c > 255; });
  std::vector<std::uint16_t> image(wide ? 2 * n : n);
  for (std::size_t i = 0; i < n; ++i)
  {
    image[i] = codes[i] & 0xFF;
    if (wide)
    {
      image[n + i] = codes[i] >> 8;
    }
  }
  return encodeGrayPng(image.data(), width, wide ? 2 * height : height, 8, level);
}

std::vector<std::uint16_t> readCodes(const std::string& directory, const std::string& name,
  int width, int height, int rows, const std::string& where)
{
  const std::string path = (std::filesystem::path(directory) / name).string();
  std::vector<std::uint16_t> image;
  try
  {
    image = decodeGrayPng(files::readBytes(directory, name, ""), width, rows, 8, path);
  }
  catch (const StoreError& e)
  {
    storeFail(where + ": " + e.what());
  }
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<std::uint16_t> out(n);
  for (std::size_t p = 0; p < n; ++p)
  {
    out[p] = static_cast<std::uint16_t>(image[p] | (rows == height ? 0 : image[n + p] << 8));
  }
  return out;
}

namespace
{
std::string binFile(int k)
{
  char buf[64];
  std::snprintf(buf, sizeof buf, "attenuation/bin_%03d.png", k);
  return buf;
}
}

std::pair<Json, Json> encode(const float* attenuation, const float* transmittance, int width,
  int height, int bins, const Json& params, EncodedFiles& files)
{
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const double step = params.contains("step") ? params["step"].get<double>() : DefaultStep;
  const int level = params.contains("level") ? params["level"].get<int>() : 9;
  const Codes c = quantize(attenuation, transmittance, pixels, static_cast<std::size_t>(bins), step);
  std::vector<std::vector<std::uint8_t>> pngs(static_cast<std::size_t>(bins) + 1);
  forEachIndex(pngs.size(),
    [&](std::size_t i)
    {
      if (i == 0)
      {
        pngs[0] = planePng(c.t, width, height, level);
        return;
      }
      std::vector<std::uint16_t> plane(pixels);
      for (std::size_t p = 0; p < pixels; ++p)
      {
        plane[p] = c.f[p * static_cast<std::size_t>(bins) + (i - 1)];
      }
      pngs[i] = planePng(plane, width, height, level);
    });
  Json common = Json::object();
  common["encoding"] = Encoding;
  common["step"] = c.step;
  common["power"] = Power;
  common["knee"] = knee();
  Json f = common, t = common;
  f["shape"] = std::vector<std::int64_t>{ height, width, bins };
  t["shape"] = std::vector<std::int64_t>{ height, width };
  std::vector<std::string> names;
  for (int k = 0; k < bins; ++k)
  {
    names.push_back(binFile(k));
  }
  f["files"] = names;
  f["transmittance"] = "transmittance.png";
  t["files"] = std::vector<std::string>{ "transmittance.png" };
  // Files in the order Python lists them: F's planes, then T's.
  for (int k = 0; k < bins; ++k)
  {
    files.emplace_back(names[static_cast<std::size_t>(k)], std::move(pngs[static_cast<std::size_t>(k) + 1]));
  }
  files.emplace_back("transmittance.png", std::move(pngs[0]));
  return { f, t };
}

void decoded(const float* attenuation, const float* transmittance, std::size_t pixels,
  std::size_t bins, double step, std::vector<float>& f, std::vector<float>& t)
{
  const Codes c = quantize(attenuation, transmittance, pixels, bins, step);
  const double a = Power, k = knee();
  f.assign(pixels * bins, 0.0f);
  t.assign(pixels, 0.0f);
  for (std::size_t p = 0; p < pixels; ++p)
  {
    t[p] = static_cast<float>(decodeT(c.t[p], c.step, a, k));
    for (std::size_t b = 0; b < bins; ++b)
    {
      f[p * bins + b] = static_cast<float>(decodeF(c.f[p * bins + b], c.t[p], c.step, a, k));
    }
  }
}

namespace
{
double numberIn(const Json& record, const char* key, double lo, double hi, const std::string& where)
{
  const auto it = record.find(key);
  if (it == record.end() || !isJsonNumber(*it) || !(it->get<double>() >= lo && it->get<double>() <= hi))
  {
    storeFail(where + ": '" + key + "' must be a number in [" + pythonFloatRepr(lo) + ", " +
      pythonFloatRepr(hi) + "], got " + (it == record.end() ? std::string("nothing") : shortJson(*it)));
  }
  return it->get<double>();
}

class LightPayload : public ArrayPayload
{
public:
  LightPayload(const std::filesystem::path& directory, const Json& record,
    const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where)
  {
    const std::string key = "arrays." + name;
    this->Where = where + ": " + key;
    this->Shape = shape;
    this->Encoding = light::Encoding;
    this->Directory = directory.string();
    layout::requireKeys(record, { "files", "step", "power", "knee" }, this->Where);
    this->Step = numberIn(record, "step", MinStep / 2, 1.0, this->Where);
    this->A = numberIn(record, "power", 0.01, 1.0, this->Where);
    this->K = numberIn(record, "knee", 1e-9, 1.0, this->Where);
    const bool cube = shape.size() == 3;
    if ((cube && name != "attenuation") || (!cube && name != "transmittance"))
    {
      storeFail(this->Where + ": png-light holds only attenuation and transmittance");
    }
    const std::size_t planes = cube ? static_cast<std::size_t>(shape[2]) : 1;
    const Json& files = record["files"];
    if (!files.is_array() || files.size() != planes)
    {
      storeFail(this->Where + ": 'files' must list " + std::to_string(planes) + " file names");
    }
    std::vector<Json> names(files.begin(), files.end());
    if (cube)
    {
      layout::requireKeys(record, { "transmittance" }, this->Where);
      names.push_back(record["transmittance"]);
    }
    const auto width = static_cast<std::uint32_t>(shape[1]);
    const auto height = static_cast<std::uint32_t>(shape[0]);
    for (std::size_t i = 0; i < names.size(); ++i)
    {
      const std::string rel =
        layout::plainRelative(names[i], key + ".files[" + std::to_string(i) + "]", where);
      const std::string path = (directory / rel).string();
      const PngHeader h = files::codePlaneHeader(this->Directory, rel, this->Where, width, height);
      this->Names.push_back(rel);
      this->Rows.push_back(static_cast<int>(h.height));
      if (i < planes)
      {
        this->Paths.push_back(path);
      }
    }
  }

  std::vector<float> load() const override
  {
    const int width = static_cast<int>(this->Shape[1]), height = static_cast<int>(this->Shape[0]);
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    const std::size_t planes = this->Shape.size() == 3 ? static_cast<std::size_t>(this->Shape[2]) : 1;
    std::vector<float> out(pixels * planes);
    if (this->Shape.size() == 2)
    {
      const std::vector<std::uint16_t> t = this->codes(0);
      for (std::size_t p = 0; p < pixels; ++p)
      {
        out[p] = this->checked(decodeT(t[p], this->Step, this->A, this->K), 0);
      }
      return out;
    }
    const std::vector<std::uint16_t> t = this->codes(planes);
    forEachIndex(planes,
      [&](std::size_t k)
      {
        const std::vector<std::uint16_t> q = this->codes(k);
        for (std::size_t p = 0; p < pixels; ++p)
        {
          out[p * planes + k] = this->checked(decodeF(q[p], t[p], this->Step, this->A, this->K), k);
        }
      });
    return out;
  }

private:
  std::vector<std::uint16_t> codes(std::size_t i) const
  {
    return readCodes(this->Directory, this->Names[i], static_cast<int>(this->Shape[1]),
      static_cast<int>(this->Shape[0]), this->Rows[i], this->Where);
  }

  float checked(double v, std::size_t plane) const
  {
    if (!std::isfinite(v) || v > Float32Max)
    {
      storeFail(this->Where + ": " + this->Names[plane] + ": codes decode beyond float32's range");
    }
    return static_cast<float>(v);
  }

  std::string Directory;
  std::vector<std::string> Names;
  std::vector<int> Rows;
  double Step = 0.0, A = Power, K = 0.0;
};
}

std::unique_ptr<ArrayPayload> open(const std::filesystem::path& directory, const Json& record,
  const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where)
{
  return std::make_unique<LightPayload>(directory, record, shape, name, where);
}
}
}
