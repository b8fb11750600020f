// Internals of the in-situ adaptor shared by the C API (rafInsitu.cxx), its parts, the native
// path (rafInsituNative.cxx) and the Catalyst path (a separate module, rafInsituCatalyst.cxx, loaded
// only when a configuration asks for it, so that libraf_insitu never needs Python or VTK).
#ifndef rafInsituInternal_h
#define rafInsituInternal_h

#include "raf_insitu.h"

#include "rafInsituBlock.h"
#include "rafOutputFields.h"

#include "rafCamera.h"
#include "rafOptions.h"
#include "rafCompositeSchedule.h"
#include "rafDistributedRaf.h"
#include "rafRenderer.h"

// clang-format off
#include "vtk_nlohmannjson.h"
#include VTK_NLOHMANN_JSON(json.hpp)
// clang-format on

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace raf
{
namespace insitu
{
using Json = nlohmann::ordered_json;

/// The clock of the adaptor's cost report (monotonic: a wall-clock jump never makes a phase negative).
using Clock = std::chrono::steady_clock;

/// Seconds from t to now.
inline double since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// A failure with its RAF_INSITU_* code.
class Error : public std::runtime_error
{
public:
  Error(int code, const std::string& message)
    : std::runtime_error(message)
    , Code(code)
  {
  }
  int code() const { return this->Code; }

private:
  int Code;
};

[[noreturn]] inline void fail(int code, const std::string& message)
{
  throw Error(code, message);
}

/// One view of a step: an explicit camera, or the default view turned by an azimuth.
struct View
{
  bool explicitCamera = false;
  CameraSpec camera;
  double azimuth = 0.0;
};

/// A validated configuration (docs/insitu.md; the same keys as
/// Python/catalyst/raf_catalyst_support.py).
struct Config
{
  std::string mode = "native";
  std::string script;  ///< resolved pipeline script (catalyst)
  std::string channel = "input";
  std::string array;   ///< empty: the block's first array
  int component = 0;   ///< -1: magnitude
  int bins = 16;
  int width = 512, height = 512;
  bool customRange = false;
  double range[2] = { 0.0, 1.0 };
  std::vector<View> views;
  double elevation = 0.0, zoom = 1.0;
  bool parallel = false;
  /// Opacity nodes (v, a, midpoint, sharpness); empty: the filter's ramp over the range.
  std::vector<std::array<double, 4>> opacity;
  bool opacityNeedsResampling = false; ///< a node with midpoint != 0.5 or sharpness != 0
  double sampleDistance = 0.0, unitDistance = 1.0;
  bool depthMoment = false, opticalDepth = false;
  /// channels optical_depth_moments: M1, M2 per bin (implies opticalDepth; conventions item 18)
  bool opticalDepthMoments = false;
  int depthLayers = 1; ///< interval RAFs of L per-pixel depth intervals besides the RAF (docs/format.md)
  std::string encoding = options::DefaultEncoding; ///< overwritten by the config (key default)
  Json encodingParams; ///< null or an object
  std::string output;  ///< absolute path of the store
  bool overwrite = false;
  std::int64_t frequency = 1, start = 0;
  int threads = 0;
  CompositeStrategy strategy = CompositeStrategy::TwoThreeSwap;
  BoundaryExchangeMode exchange = BoundaryExchangeMode::Automatic;
  bool separatePhases = false;
  bool piecesAsGiven = true; ///< Catalyst path: the filter takes the blocks as the producer holds them
  bool report = true;
  Json doc;            ///< the effective configuration (after $RAF_CATALYST_<KEY>)
  std::string where;   ///< where it came from, for messages

  bool triggered(std::int64_t step) const
  {
    return step >= this->start && (step - this->start) % this->frequency == 0;
  }
};

/// Reads and checks a configuration: `spec` is a file path, JSON text ("{..."), or empty
/// ($RAF_CATALYST_CONFIG, else defaults); $RAF_CATALYST_<KEY> replace keys. Throws Error
/// (RAF_INSITU_ERROR_CONFIG) naming the key.
Config readConfig(const std::string& spec);


/// Per-rank figures of one triggered step (seconds), summed over its views.
struct Figures
{
  double exchange = 0, sampling = 0, compositing = 0, gather = 0, write = 0;
  double writeBehind = 0; ///< rank 0's writer thread, off the critical path (native path)
  double writeBehindCpu = 0; ///< the CPU time of that thread
  double bytes = 0;       ///< of the entries written (by the writer thread: when finished)
  int entries = 0;
};

/// This rank's rows of one view's image, as compositing left them, in the store's order (row 0
/// on top; with `bottomUp`, VTK's order: the rows of the same span, last first): each channel
/// holds (rows[1] - rows[0]) x width x its components floats (null when the channel was not
/// computed), and `fields` the image's field data (rafOutputFields.h).
struct ViewImage
{
  int width = 0, height = 0, bins = 0;
  int rows[2] = { 0, 0 }; ///< store rows [first, end)
  /// The channels' rows run bottom to top (a VTK image's, as the Catalyst path's filter left
  /// them): the gather reverses them on the way, without a copy.
  bool bottomUp = false;
  /// One set of RAF channels of those rows: the whole ray's, or one depth layer's.
  struct Channels
  {
    const float* attenuation = nullptr;
    const float* transmittance = nullptr;
    const float* depthMoment = nullptr;
    const float* opticalDepth = nullptr;
    const float* moment1 = nullptr;
    const float* moment2 = nullptr;
  };
  const float* attenuation = nullptr;
  const float* transmittance = nullptr;
  const float* depthMoment = nullptr;
  const float* opticalDepth = nullptr;
  const float* moment1 = nullptr;
  const float* moment2 = nullptr;
  /// With depth_layers L > 1: the same rows of each layer's interval RAF, front first (their
  /// boundaries are the field raf_layer_boundaries); empty otherwise.
  std::vector<Channels> layers;
  std::vector<FieldArray> fields;
};

/// Both paths hand each view's image to this (rafInsituDelivery.h): rows to rank 0, then the
/// entry, written off the critical path. Collective.
class Delivery
{
public:
  virtual ~Delivery() = default;
  /// `path` names the path in the entry ("native", "catalyst"); `generateSeconds` is what the
  /// view cost before; gather and write times are added to `f`. A write failure of rank 0
  /// comes back in `localError` and clears `writing` (no further entry of this step). A rank
  /// that comes with `localError` set (its image is missing or bad) still takes part, with no
  /// rows, and says so in the gather of the row spans: rank 0 then writes no entry (clears
  /// `writing`), so the ranks need no agreement of their own before the delivery.
  virtual void deliver(std::int64_t step, double time, int view, const PreparedBlock& p,
    const ViewImage& image, const char* path, double generateSeconds, Figures& f,
    bool& writing, std::string& localError, int& localCode) = 0;
};

struct Context
{
  MPI_Comm comm = MPI_COMM_NULL; ///< the adaptor's own duplicate
  int rank = 0, size = 1;
  const Config* config = nullptr;
  Delivery* delivery = nullptr; ///< owned by the C API, alive while the path is
};

/// A path: native or Catalyst. Every method is collective. A failure that every rank sees
/// throws Error on every rank; a failure of one rank's own part (rank 0 writing, say) is
/// returned in `localError` so that the adaptor agrees on it.
class Backend
{
public:
  virtual ~Backend() = default;
  virtual void initialize(const Context& context) = 0;
  virtual Figures execute(std::int64_t step, double time, const PreparedBlock& block,
    std::string& localError, int& localCode) = 0;
  /// Finishes the path (the native path's writer thread: every queued entry written) and
  /// returns what was finished since the last step; a failure of this rank's own part is
  /// returned in `localError`.
  virtual Figures finalize(std::string& localError, int& localCode) = 0;
};

std::unique_ptr<Backend> newNativeBackend();

/// The Catalyst path, from its module (rafInsituCatalystLoader.cxx); throws Error
/// (RAF_INSITU_ERROR_CATALYST) when it cannot be loaded.
std::unique_ptr<Backend> loadCatalyst();

/// The entry point of the Catalyst module (raf_insitu_catalyst.so).
using CatalystFactory = Backend* (*)();
#define RAF_INSITU_CATALYST_FACTORY "raf_insitu_new_catalyst_backend"

/// The folder holding libraf_insitu (where its Catalyst module and script are looked for).
std::string libraryDirectory();

/// The library's version, the generator string of the entries.
const char* version();

/// Sum of the sizes of the files under `path` (0 when it does not exist).
double directoryBytes(const std::string& path);

/// The metadata an entry gets besides what the writer derives, identical on both paths but
/// for `generator`, `timings` and `insitu.path` (docs/insitu.md).
Json sourceMeta(const Config& c, const PreparedBlock& b);
}
}

#endif
