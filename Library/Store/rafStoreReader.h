/**
 * Reading RAF stores and entries (docs/format.md) in every encoding, without VTK; the C++ twin
 * of Python/raf/store.py.
 *
 *     raf::StoreReader store("out.raf");            // a store directory or its raf.json,
 *                                                   // or an entry directory or its meta.json
 *     const raf::StoreEntry& e = store.entry(0, 0); // (time_step, view); -1 = whichever there is
 *     std::vector<float> F = e.readArray("attenuation");   // (H, W, N), row 0 at the top
 *     raf::EntryArrays all = e.readArrays();
 *
 * Opening validates everything that can be checked without decoding payloads: format and
 * version, encoding, required keys, shapes against size and bins, the byte size of every float32
 * file, the header (size, bit depth, gray) of every PNG plane, paths inside the entry. The arrays
 * are decoded on request; decoding checks the rest (CRCs, compressed data, component counts,
 * NaN). Every failure is a raf::StoreError naming the file and the entry, e.g.
 * "out.raf/t000000_v000/meta.json (entry time step 0, view 0): arrays.attenuation: ...".
 * Reading is lenient where the format allows it: unknown keys are ignored, and descriptive keys
 * (camera, opacity, ...) are not required.
 */
#ifndef rafStoreReader_h
#define rafStoreReader_h

#include "rafEncodings.h"
#include "rafJson.h"
#include "rafStoreError.h"
#include "rafStoreTypes.h"

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace raf
{
/// One (time step, view) of a store: the RAF of one image and its metadata.
class StoreEntry
{
public:
  /// Opens and validates the entry in `directory` (which holds meta.json).
  explicit StoreEntry(const std::string& directory);

  const std::string& directory() const { return this->Directory; }
  /// "DIR/meta.json (entry time step T, view V)", the prefix of this entry's errors.
  const std::string& where() const { return this->Where; }
  int formatVersion() const { return this->Version; }
  int timeStep() const { return this->TimeStep; }
  double time() const { return this->Time; }
  int view() const { return this->View; }
  int width() const { return this->Width; }
  int height() const { return this->Height; }
  int bins() const { return this->Bins; }
  std::array<double, 2> range() const { return this->Range; }
  /// The optional channels present, of depth_moment, optical_depth, optical_depth_moment1 and
  /// optical_depth_moment2.
  const std::vector<std::string>& channels() const { return this->Channels; }
  /// meta.json `moment_origin` (0 when the entry has no optical-depth moments).
  double momentOrigin() const { return this->MomentOrigin; }
  /// "float32", "png16", "png8", "gmm", "gmm-fixed" or "kde".
  const std::string& encoding() const { return this->Encoding; }
  /// The encoder's parameters as stored (informative; empty for float32).
  const Json& encodingParams() const { return this->EncodingParams; }
  /// meta.json as read.
  const Json& meta() const { return this->Meta; }
  /// The descriptive keys of meta.json that are present and valid (others are left unset).
  EntryMeta describe() const;

  /// True for "attenuation", "transmittance", each channel present, and "ground_truth_rgb" /
  /// "ground_truth_transmittance" when the entry has a ground truth.
  bool hasArray(const std::string& name) const;
  /// The names hasArray() accepts, in meta.json order.
  std::vector<std::string> arrayNames() const;
  /// Shape of array `name`: (H, W, N), (H, W), or (H, W, 3) for ground_truth_rgb.
  std::vector<std::int64_t> arrayShape(const std::string& name) const;
  /// The float32 values of array `name`, decoded whatever its encoding; StoreError if the
  /// entry has no such array or its files are damaged.
  std::vector<float> readArray(const std::string& name) const;
  /// Every payload array (F, T and the channels present).
  EntryArrays readArrays() const;
  /// The files of array `name` and their total size in bytes (what an encoding costs).
  std::uintmax_t arrayBytes(const std::string& name) const;

  /// Depth layers (docs/format.md, "Depth layers"): L, or 1 for an entry without layers (its
  /// RAF is one interval), as Python's Entry.depth_layers.
  int depthLayers() const { return std::max(1, static_cast<int>(this->LayerPayloads.size())); }
  /// Whether the entry stores layers (L > 1).
  bool hasLayers() const { return !this->LayerPayloads.empty(); }
  /// The L + 1 view depths bounding the layers, front first (empty without layers).
  const std::vector<double>& layerBoundaries() const { return this->LayerBoundaries; }
  /// Array `name` (attenuation, transmittance, or a channel of the entry) of layer `layer`
  /// (0 = front), decoded whatever its encoding; StoreError for a layer or array it lacks.
  std::vector<float> readLayerArray(int layer, const std::string& name) const;
  /// Every payload array of layer `layer`, with the entry's size, bins and channels.
  EntryArrays readLayer(int layer) const;
  /// The files of array `name` of layer `layer` and their total size in bytes.
  std::uintmax_t layerArrayBytes(int layer, const std::string& name) const;

  bool hasGroundTruth() const { return this->HasGroundTruth; }
  /// The ground truth with its arrays decoded. `png` is Composite when the entry has a
  /// ground_truth.png (rewriting it regenerates the same image) and None otherwise.
  GroundTruth readGroundTruth() const;
  /// Path of ground_truth.png, or "" when there is none.
  const std::string& groundTruthPng() const { return this->GroundTruthPngPath; }

private:
  const ArrayPayload& payload(const std::string& name) const;
  const ArrayPayload& layerPayload(int layer, const std::string& name) const;
  void openLayers(const Json& spec);

  std::string Directory;
  std::string Where;
  Json Meta;
  int Version = 1;
  int TimeStep = 0;
  double Time = 0.0;
  int View = 0;
  int Width = 0;
  int Height = 0;
  int Bins = 0;
  std::array<double, 2> Range{ { 0.0, 1.0 } };
  std::vector<std::string> Channels;
  double MomentOrigin = 0.0;
  std::string Encoding;
  Json EncodingParams;
  bool HasGroundTruth = false;
  std::string GroundTruthPngPath;
  /// Array name -> validated payload (shared: entries are copied into vectors).
  std::map<std::string, std::shared_ptr<const ArrayPayload>> Payloads;
  /// One map like Payloads per depth layer, front first (empty: no layers).
  std::vector<std::map<std::string, std::shared_ptr<const ArrayPayload>>> LayerPayloads;
  std::vector<double> LayerBoundaries;
};

/// A store (a directory indexed by raf.json) or a single entry.
class StoreReader
{
public:
  /// Opens `path`: a store directory or its raf.json, or an entry directory or its meta.json.
  /// Every entry the index lists is opened and validated.
  explicit StoreReader(const std::string& path);

  /// False when `path` was an entry (then entries() holds just it and index() is null).
  bool isStore() const { return this->IsStore; }
  /// The store (or entry) directory.
  const std::string& path() const { return this->Path; }
  /// raf.json as read (null for an entry).
  const Json& index() const { return this->Index; }
  /// The entries sorted by (time step, view).
  const std::vector<StoreEntry>& entries() const { return this->Entries; }
  std::size_t size() const { return this->Entries.size(); }
  /// The entry of `timeStep` and `view`; -1 means "whichever there is". StoreError listing the
  /// (time step, view) pairs held unless exactly one entry matches.
  const StoreEntry& entry(int timeStep = -1, int view = -1) const;
  /// The distinct time steps and views, ascending.
  std::vector<int> timeSteps() const;
  std::vector<int> views() const;

private:
  std::string Path;
  bool IsStore = false;
  Json Index;
  std::vector<StoreEntry> Entries;
};

/// Reads and validates raf.json of the store in `directory` without opening any entry: format,
/// version, and every record (time_step, view, a safe path, no pair twice). Returns the document;
/// its "entries" is the list of records. The writer appends through this.
Json readStoreIndex(const std::string& directory);

/// The descriptive keys of a meta.json document that are present and valid (the others are left
/// unset, since readers are lenient about them); StoreEntry::describe() of an open entry.
EntryMeta describeEntryMeta(const Json& meta);

/// True when `path` is a directory holding raf.json.
bool isStoreDirectory(const std::string& path);
}

#endif
