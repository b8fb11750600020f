#include "rafPngDepth.h"

#include "rafLight.h"
#include "rafStoreError.h"
#include "rafStoreFiles.h"
#include "rafStoreLayout.h"
#include "rafWorkers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace raf
{
namespace pngdepth
{
namespace
{
constexpr double Power = 0.2;
constexpr double CarryLimit = 0.5;
constexpr double MaxCode = 65535.0;
constexpr double Tiny = 1e-300;
// Correctly rounded e, exp(-1) and ln 10, as the Python and TypeScript readers write them.
constexpr double E = 2.718281828459045;
constexpr double E1 = 0.36787944117144233;
constexpr double Ln10 = 2.302585092994046;
const double Phi1 = 1.0 - E1;
const double Phi2 = Phi1 + Ln10 / E;
const double PhiInf = Phi2 + E1;
const double Inf = std::numeric_limits<double>::infinity();

double scaleOf(double reach, double step)
{
  return std::pow(std::max(reach, Tiny), Power) / step;
}

double decodeTau(double q, double scale, double top)
{
  return q >= top ? Inf : phiInverse(q / scale);
}

std::string binFile(int k)
{
  char buf[64];
  std::snprintf(buf, sizeof buf, "attenuation/bin_%03d.png", k);
  return buf;
}
}

double phi(double t)
{
  if (t <= 0.5)
  {
    return -std::expm1(-2.0 * t);
  }
  if (t <= 5.0)
  {
    return Phi1 + std::log(t / 0.5) / E;
  }
  return PhiInf - std::exp(-0.2 * t);
}

double phiInverse(double u)
{
  if (u <= Phi1)
  {
    return -0.5 * std::log1p(-u);
  }
  if (u <= Phi2)
  {
    return 0.5 * std::exp((u - Phi1) * E);
  }
  return -5.0 * std::log(std::max(PhiInf - u, Tiny));
}

bool applies(const float* attenuation, const float* transmittance, std::size_t pixels,
  std::size_t bins)
{
  for (std::size_t p = 0; p < pixels; ++p)
  {
    double total = transmittance[p];
    for (std::size_t b = 0; b < bins; ++b)
    {
      total += attenuation[p * bins + b];
    }
    if (!(std::abs(total - 1.0) <= SumTolerance))
    {
      return false;
    }
  }
  return true;
}

std::vector<std::uint16_t> quantize(const float* attenuation, const float* transmittance,
  std::size_t pixels, std::size_t bins, double step)
{
  std::vector<std::uint16_t> codes(pixels * bins, 0);
  const std::size_t chunk = 4096;
  forEachIndex((pixels + chunk - 1) / chunk,
    [&](std::size_t c)
    {
      std::vector<double> reaching(bins);
      const std::size_t end = std::min(pixels, (c + 1) * chunk);
      for (std::size_t p = c * chunk; p < end; ++p)
      {
        const float* f = attenuation + p * bins;
        // The light reaching each bin, T + sum of the bins at or behind it (raf.layers).
        double behind = 0.0;
        for (std::size_t k = bins; k-- > 0;)
        {
          behind += static_cast<double>(f[k]);
          reaching[k] = static_cast<double>(transmittance[p]) + behind;
        }
        double reach = 1.0, carry = 0.0;
        // The scale only changes with the light reaching a bin, which only a lit bin changes:
        // computed again after each lit bin, not for every bin (pow is the slowest call here).
        double scale = scaleOf(reach, step);
        double top = std::ceil(PhiInf * scale);
        for (std::size_t k = 0; k < bins; ++k)
        {
          const double fk = f[k];
          if (!(fk > 0.0))
          {
            // An empty bin: code 0 (the codes start at 0), which decodes to an optical depth of
            // exactly 0, so the light and the carry pass on unchanged. Most bins of most pixels
            // are empty; skipping them gives the same codes as coding them.
            continue;
          }
          double a = reaching[k] > 0.0 ? fk / reaching[k] : 0.0;
          a = std::clamp(a, 0.0, 1.0);
          const double t = -std::log1p(-a);
          const bool opaque = std::isinf(t);
          const double t0 = opaque ? 0.0 : t;
          const double u0 = phi(t0) * scale;
          const double u = std::clamp(
            phi(std::max(t0 + carry, 0.0)) * scale, u0 - CarryLimit, u0 + CarryLimit);
          double q = opaque ? top : std::min(std::floor(u + 0.5), top - 1.0);
          q = std::min(q, MaxCode);
          const double tHat = decodeTau(q, scale, top);
          if (!opaque)
          {
            carry = (carry + t) - tHat;
          }
          codes[p * bins + k] = static_cast<std::uint16_t>(q);
          const double before = reach;
          reach = reach * std::exp(-tHat);
          if (reach != before)
          {
            scale = scaleOf(reach, step);
            top = std::ceil(PhiInf * scale);
          }
        }
      }
    });
  return codes;
}

void decode(const std::uint16_t* codes, std::size_t pixels, std::size_t bins, double step,
  double* attenuation, double* transmittance)
{
  for (std::size_t p = 0; p < pixels; ++p)
  {
    double reach = 1.0;
    double scale = scaleOf(reach, step); // again only after a lit bin (as quantize)
    for (std::size_t k = 0; k < bins; ++k)
    {
      if (codes[p * bins + k] == 0)
      {
        attenuation[p * bins + k] = 0.0; // an empty bin: no light, the light passes on
        continue;
      }
      const double tHat = decodeTau(codes[p * bins + k], scale, std::ceil(PhiInf * scale));
      attenuation[p * bins + k] = reach * -std::expm1(-tHat);
      const double before = reach;
      reach = reach * std::exp(-tHat);
      if (reach != before)
      {
        scale = scaleOf(reach, step);
      }
    }
    transmittance[p] = reach;
  }
}

std::pair<Json, Json> encode(const float* attenuation, const float* transmittance, int width,
  int height, int bins, const Json& params, EncodedFiles& files)
{
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const auto nb = static_cast<std::size_t>(bins);
  const double step = params.contains("step") ? params["step"].get<double>() : DefaultStep;
  const int level = params.contains("level") ? params["level"].get<int>() : DefaultLevel;
  const std::vector<std::uint16_t> codes = quantize(attenuation, transmittance, pixels, nb, step);
  std::vector<std::vector<std::uint8_t>> pngs(nb);
  forEachIndex(nb,
    [&](std::size_t k)
    {
      std::vector<std::uint16_t> plane(pixels);
      for (std::size_t p = 0; p < pixels; ++p)
      {
        plane[p] = codes[p * nb + k];
      }
      pngs[k] = light::planePng(plane, width, height, level);
    });
  std::vector<std::string> names;
  for (int k = 0; k < bins; ++k)
  {
    names.push_back(binFile(k));
  }
  Json f = Json::object();
  f["encoding"] = Encoding;
  f["step"] = step;
  f["files"] = names;
  Json t = f;
  f["shape"] = std::vector<std::int64_t>{ height, width, bins };
  t["shape"] = std::vector<std::int64_t>{ height, width };
  for (std::size_t k = 0; k < nb; ++k)
  {
    files.emplace_back(names[k], std::move(pngs[k]));
  }
  return { f, t };
}

namespace
{
class DepthPayload : public ArrayPayload
{
public:
  DepthPayload(const std::filesystem::path& directory, const Json& record,
    const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where)
  {
    const std::string key = "arrays." + name;
    this->Where = where + ": " + key;
    this->Shape = shape;
    this->Encoding = pngdepth::Encoding;
    this->Directory = directory.string();
    const bool cube = shape.size() == 3;
    if ((cube && name != "attenuation") || (!cube && name != "transmittance"))
    {
      storeFail(this->Where + ": png-depth holds only attenuation and transmittance");
    }
    layout::requireKeys(record, { "files", "step" }, this->Where);
    const Json& st = record["step"];
    if (!isJsonNumber(st) || !(st.get<double>() >= MinStep && st.get<double>() <= MaxStep))
    {
      storeFail(this->Where + ": 'step' must be a number in [" + pythonFloatRepr(MinStep) + ", " +
        pythonFloatRepr(MaxStep) + "], got " + shortJson(st));
    }
    this->Step = st.get<double>();
    const Json& files = record["files"];
    if (!files.is_array() || files.empty() ||
      (cube && files.size() != static_cast<std::size_t>(shape[2])))
    {
      storeFail(this->Where + ": 'files' must list " +
        (cube ? std::to_string(shape[2]) : std::string("the bins'")) + " file names, one per bin");
    }
    if (files.size() > static_cast<std::size_t>(layout::MaxBins))
    {
      storeFail(this->Where + ": 'files' lists " + std::to_string(files.size()) +
        " planes, more than " + std::to_string(layout::MaxBins) + " bins");
    }
    const auto width = static_cast<std::uint32_t>(shape[1]);
    const auto height = static_cast<std::uint32_t>(shape[0]);
    for (std::size_t i = 0; i < files.size(); ++i)
    {
      const std::string rel =
        layout::plainRelative(files[i], key + ".files[" + std::to_string(i) + "]", where);
      const std::string path = (directory / rel).string();
      const PngHeader h = files::codePlaneHeader(this->Directory, rel, this->Where, width, height);
      this->Names.push_back(rel);
      this->Rows.push_back(static_cast<int>(h.height));
      if (cube)
      {
        this->Paths.push_back(path); // T's record lists F's planes: they belong to F
      }
    }
  }

  std::vector<float> load() const override
  {
    const int width = static_cast<int>(this->Shape[1]), height = static_cast<int>(this->Shape[0]);
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    const std::size_t bins = this->Names.size();
    std::vector<std::uint16_t> codes(pixels * bins);
    forEachIndex(bins,
      [&](std::size_t k)
      {
        const std::vector<std::uint16_t> plane = light::readCodes(this->Directory, this->Names[k],
          width, height, this->Rows[k], this->Where);
        for (std::size_t p = 0; p < pixels; ++p)
        {
          codes[p * bins + k] = plane[p];
        }
      });
    std::vector<double> f(pixels * bins), t(pixels);
    const std::size_t chunk = 4096;
    forEachIndex((pixels + chunk - 1) / chunk,
      [&](std::size_t c)
      {
        const std::size_t begin = c * chunk, n = std::min(pixels, begin + chunk) - begin;
        decode(codes.data() + begin * bins, n, bins, this->Step, f.data() + begin * bins,
          t.data() + begin);
      });
    const std::vector<double>& out = this->Shape.size() == 3 ? f : t;
    return std::vector<float>(out.begin(), out.end());
  }

private:
  std::string Directory;
  std::vector<std::string> Names;
  std::vector<int> Rows;
  double Step = DefaultStep;
};
}

std::unique_ptr<ArrayPayload> open(const std::filesystem::path& directory, const Json& record,
  const std::vector<std::int64_t>& shape, const std::string& name, const std::string& where)
{
  return std::make_unique<DepthPayload>(directory, record, shape, name, where);
}
}
}
