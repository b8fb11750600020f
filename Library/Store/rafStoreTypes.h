/**
 * The data of one RAF store entry as C++ values: what raf::StoreWriter writes and what
 * raf::StoreEntry reads back (docs/format.md). Plain structs, no VTK, so that the in-situ
 * adaptor can fill them straight from the core's RafImage.
 *
 * Arrays are float32 in C order with **row 0 at the top** of the image (the store's and PNG's
 * order; a VTK image runs the other way): element (y, x, k) of an (H, W, N) array is at
 * index (y * W + x) * N + k.
 */
#ifndef rafStoreTypes_h
#define rafStoreTypes_h

#include "rafJson.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace raf
{
/// The payload arrays of an entry.
struct EntryArrays
{
  int width = 0;  ///< W, pixels
  int height = 0; ///< H, pixels
  int bins = 0;   ///< N, 1..256
  std::vector<float> attenuation;   ///< F, H * W * N values, required
  std::vector<float> transmittance; ///< T, H * W values, required
  std::vector<float> depthMoment;   ///< D, H * W * N values, or empty (channel absent)
  std::vector<float> opticalDepth;  ///< Tau, H * W * N values (may hold +inf), or empty
  /// The optical-depth moments M1 = sum tau w and M2 = sum tau w^2 (docs/conventions.md item
  /// 18), H * W * N values each (may hold +inf), both or neither, only with opticalDepth.
  std::vector<float> opticalDepthMoment1;
  std::vector<float> opticalDepthMoment2;

  /// Payload `name` (layout::payloadNames()).
  const std::vector<float>& payload(const std::string& name) const
  {
    return name == "attenuation"  ? this->attenuation
      : name == "transmittance"   ? this->transmittance
      : name == "depth_moment"    ? this->depthMoment
      : name == "optical_depth"   ? this->opticalDepth
      : name == "optical_depth_moment1" ? this->opticalDepthMoment1
                                        : this->opticalDepthMoment2;
  }
  std::vector<float>& payload(const std::string& name)
  {
    return const_cast<std::vector<float>&>(static_cast<const EntryArrays*>(this)->payload(name));
  }
};

/// The VTK camera fields of the contract (section 2).
struct StoreCamera
{
  std::array<double, 3> position{ { 0.0, 0.0, 1.0 } };
  std::array<double, 3> focalPoint{ { 0.0, 0.0, 0.0 } };
  std::array<double, 3> viewUp{ { 0.0, 1.0, 0.0 } };
  double viewAngle = 30.0; ///< degrees, vertical
  bool parallelProjection = false;
  double parallelScale = 1.0;
};

/// The descriptive keys of meta.json (docs/format.md, "meta.json"). Only `range` is required;
/// an unset optional is left out of the file. The keys the writer derives from the arrays
/// (format, size, bins, channels, arrays, encoding, ...) are not here.
struct EntryMeta
{
  std::array<double, 2> range{ { 0.0, 1.0 } }; ///< bin range [s0, s1], s0 < s1
  std::optional<std::string> rangeMode;        ///< "auto" or "custom"
  std::optional<std::string> array;            ///< name of the binned scalar
  std::optional<int> component;                ///< component index, or -1 for "magnitude"
  std::optional<StoreCamera> camera;
  std::vector<std::array<double, 2>> opacity;  ///< [v, a] control points, sorted; empty = none
  std::optional<double> sampleDistance;        ///< dt, world units, > 0
  std::optional<double> unitDistance;          ///< u, > 0
  /// moment_origin: the view depth the optical-depth moments are measured from
  /// (raf::momentOriginOf); required, finite, when the arrays have the moments.
  std::optional<double> momentOrigin;
  Json timings;  ///< object (total_s, sampling_s, samples, threads, ...) or null
  Json source;   ///< object (input, dims, origin, spacing) or null
  std::optional<std::string> generator; ///< default "raf-cxx <version>"
  /// Any other keys (an object, or null), written as given after the ones above, e.g.
  /// {"compositing": {...}}. It must not repeat a key of this struct or a derived key.
  Json extra;
};

/// The DVR image stored beside an entry (meta.json "ground_truth").
struct GroundTruth
{
  std::vector<float> rgb;           ///< premultiplied colour, H * W * 3 values
  std::vector<float> transmittance; ///< H * W values
  std::vector<std::array<double, 4>> color;   ///< [v, r, g, b] points it was rendered with
  std::vector<std::array<double, 2>> opacity; ///< [v, a] points
  std::array<double, 3> background{ { 0.0, 0.0, 0.0 } }; ///< in [0, 1]
  std::vector<double> opacityScale; ///< per-bin opacity factors (>= 0), or empty
  /// ground_truth.png: rgb + T * background in 8 bits (Composite, the default), none, or the
  /// 8-bit RGB image in `pngImage` (Given; H * W * 3 bytes, row 0 on top).
  enum class Png
  {
    Composite,
    None,
    Given
  };
  Png png = Png::Composite;
  std::vector<std::uint8_t> pngImage;
};

/// One entry to write: which (time step, view) it is, its arrays and metadata.
struct EntryData
{
  int timeStep = 0; ///< >= 0
  double time = 0.0; ///< finite
  int view = 0;     ///< >= 0
  EntryArrays arrays;
  EntryMeta meta;
  std::optional<GroundTruth> groundTruth;
  /// Depth layers (docs/format.md, "Depth layers"): none, or 2..64 interval RAFs front first,
  /// each with the size, bins and channels of `arrays` (which stay the composed RAF), and the
  /// L + 1 non-decreasing view depths bounding them.
  std::vector<EntryArrays> layers;
  std::vector<double> layerBoundaries;
};

/// How the payloads of an entry are stored: "float32" (lossless), "png16", "png8", "gmm",
/// "gmm-fixed" or "kde", with that encoding's parameters (see checkEncodingParams in
/// rafEncodings.h; null or {} for the defaults).
struct Encoding
{
  std::string name = "float32";
  Json params;
};
}

#endif
