// Internals of the in-situ adaptor shared by the C API (rafInsitu.cxx), its parts, the native
// path (rafInsituNative.cxx) and the Catalyst path (a separate module, rafInsituCatalyst.cxx, loaded
// only when a configuration asks for it, so that libraf_insitu never needs Python or VTK).
#ifndef rafInsituInternal_h
#define rafInsituInternal_h

#include "raf_insitu.h"

#include "rafInsituBlock.h"

#include "rafCamera.h"
#include "rafCompositeSchedule.h"
#include "rafDistributedRaf.h"
#include "rafRenderer.h"

// clang-format off
#include "vtk_nlohmannjson.h"
#include VTK_NLOHMANN_JSON(json.hpp)
// clang-format on

#include <array>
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
  std::string encoding = "float32";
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
  double bytes = 0;
  int entries = 0;
};

struct Context
{
  MPI_Comm comm = MPI_COMM_NULL; ///< the adaptor's own duplicate
  int rank = 0, size = 1;
  const Config* config = nullptr;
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
  virtual void finalize() = 0;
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
