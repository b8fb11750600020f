// The field data of a RAF image: what the RayAttenuation filter (and vtkRAFStoreReader) attach
// to the image they produce, beside its point arrays, so that a writer turns it into a store
// entry and a user reads what was computed. One struct names every field; the arrays it maps
// to (docs/fielddata.md) are written by packOutputFields and read by
// unpackOutputFields only, and one step turns the fields into an entry's metadata
// (entryMetaOf), used by the filter's store writer and the in-situ adaptor's native path.
// VTK-free: the VTK side copies FieldArray values into vtkDoubleArrays and back.
#ifndef rafOutputFields_h
#define rafOutputFields_h

#include "rafStoreTypes.h"

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace raf
{
struct OutputFields
{
  /// raf_bins [1]: number of bins.
  int bins = 0;
  /// raf_range [2]: the bin range s0, s1.
  std::array<double, 2> range{ { 0.0, 1.0 } };
  /// raf_camera [12]: position x y z, focal point x y z, view up x y z, view angle (degrees),
  /// parallel projection (0 or 1), parallel scale.
  std::optional<StoreCamera> camera;
  /// raf_sampling [2]: sample distance dt, unit distance u (world units).
  struct Sampling
  {
    double sampleDistance = 0.0, unitDistance = 1.0;
  };
  std::optional<Sampling> sampling;
  /// raf_layer_boundaries [L + 1]: with depth layers (L > 1), the fractions 0, 1/L, ..., 1 of
  /// log(1 + the accumulated optical depth) closing the per-pixel intervals
  /// (docs/conventions.md item 16); the layers' images are the point arrays
  /// layer_NN_attenuation etc. Empty: no layers.
  std::vector<double> layerBoundaries;
  /// raf_moment_origin [1]: with the optical-depth moments (point arrays
  /// optical_depth_moment1/2), the view depth they are measured from (docs/conventions.md
  /// item 18; the store's moment_origin).
  std::optional<double> momentOrigin;
  /// raf_opacity [n x 2]: the opacity points (v, a) the image was computed with.
  std::vector<std::array<double, 2>> opacity;
  /// raf_timings [4]: total, sampling, exchange, compositing (seconds, this process);
  /// raf_samples [1]: samples taken by all processes; raf_threads [1]: threads per process.
  struct Timings
  {
    double total = 0.0, sampling = 0.0, exchange = 0.0, compositing = 0.0;
    double samples = 0.0;
    int threads = 1;
  };
  std::optional<Timings> timings;
  /// raf_rows [2]: the store rows this process's image holds, [first, end).
  std::optional<std::array<int, 2>> rows;
  /// raf_image_size [2]: width, height of the whole image.
  std::optional<std::array<int, 2>> imageSize;
  /// raf_compositing [5]: strategy (CompositeStrategy: 0 2-3 swap, 1 direct send, 2 gather),
  /// messages and bytes process 0 sent, boundary exchange done (0 or 1), its bytes from
  /// process 0.
  struct Compositing
  {
    int strategy = 0;
    double messagesSent = 0.0, bytesSent = 0.0;
    bool exchanged = false;
    double exchangeBytesSent = 0.0;
  };
  std::optional<Compositing> compositing;
  /// raf_row_order (string): "bottom_to_top", VTK's order (row 0 at the bottom).
  std::string rowOrder = "bottom_to_top";
};

/// One numeric field array: its name, components per tuple, values (tuples one after another).
struct FieldArray
{
  std::string name;
  int components = 1;
  std::vector<double> values;
};

/// The numeric arrays of `f` (the fields it holds; raf_row_order is the string f.rowOrder).
std::vector<FieldArray> packOutputFields(const OutputFields& f);

/// The fields from the arrays `get(name)` returns (all values of the named array, empty when
/// it is absent); a field whose array is absent or has the wrong length stays unset (bins 0,
/// range [0, 1] when raf_bins / raf_range are missing: see hasRange).
OutputFields unpackOutputFields(
  const std::function<std::vector<double>(const char* name)>& get, const std::string& rowOrder);

/// Whether `get` finds a valid raf_range (a writer's minimum).
bool hasRange(const std::function<std::vector<double>(const char* name)>& get);

/// What the Catalyst pipeline script (Python/catalyst/raf_pipeline.py) hands back to the C
/// adaptor after a step, in the data description's user data: raf_figures [8] in this order
/// (this process's seconds, summed over the step's views; bytes and entries written by process
/// 0), and raf_error (string: the agreed error, "" when the step went well). Header-only: the
/// Catalyst module reads it without linking the store library.
struct PipelineFigures
{
  double exchange = 0.0, sampling = 0.0, compositing = 0.0, gather = 0.0, write = 0.0;
  double total = 0.0, bytes = 0.0, entries = 0.0;

  static constexpr const char* FieldName = "raf_figures";
  static constexpr const char* ErrorName = "raf_error";
  static constexpr int Count = 8;

  std::array<double, Count> pack() const
  {
    return { { exchange, sampling, compositing, gather, write, total, bytes, entries } };
  }
  static PipelineFigures unpack(const double* v)
  {
    PipelineFigures f;
    f.exchange = v[0];
    f.sampling = v[1];
    f.compositing = v[2];
    f.gather = v[3];
    f.write = v[4];
    f.total = v[5];
    f.bytes = v[6];
    f.entries = v[7];
    return f;
  }
};

/// The filter result -> store entry step: the metadata the fields describe (range, camera,
/// sampling, opacity, timings with samples per second per thread, and the compositing figures
/// under extra "compositing"), on top of `base` (whose other keys stay).
EntryMeta entryMetaOf(const OutputFields& f, EntryMeta base = EntryMeta());
}

#endif
