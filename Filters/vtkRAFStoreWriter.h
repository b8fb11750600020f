/**
 * @class   vtkRAFStoreWriter
 * @brief   writes a RayAttenuation image (or a vtkRAFStoreReader output) as a RAF store entry
 *
 * The input is the RayAttenuation filter's RAF output: a 2D vtkImageData with point arrays
 * `attenuation` (N components) and `transmittance`, optionally `depth_moment` and
 * `optical_depth`, VTK rows bottom to top (`raf_row_order`), and the filter's field data, from
 * which the entry's metadata comes: `raf_range`, `raf_camera`, `raf_sampling`, `raf_opacity`,
 * `raf_timings`, `raf_samples`, `raf_threads`. An image read by vtkRAFStoreReader carries its
 * entry's meta.json (`raf_meta`), whose descriptive keys are kept. Depth layers (the filter's
 * DepthLayers > 1, or a layered entry read back: point arrays `layer_NN_attenuation`, ... and
 * field data `raf_layer_boundaries`) are written as the entry's layers, in its encoding
 * (docs/format.md, "Depth layers"). Ground-truth arrays are not
 * written (the generator, raf_generate.py, writes them).
 *
 * FileName is the store directory. Without Append a new store is written (atomically; an
 * existing store is replaced only with Overwrite on); with Append the entry is added to the
 * store, which is created when missing. Encoding is one of the store encodings, with optional
 * EncodingParameters as a JSON object ({"estimates": 8} for kde, {"components": 4} for gmm, ...;
 * docs/format.md). TimeStep -1 (default) numbers the entry by the input's time among its time
 * steps (0 without time), View is the view number (default 0), and Time defaults to the input's
 * data time (or the time step number).
 *
 * Under MPI every process holds some rows of the image (`raf_rows`): the writer gathers them to
 * process 0, which writes; every process returns the same result.
 */
#ifndef vtkRAFStoreWriter_h
#define vtkRAFStoreWriter_h

#include "RAFFiltersModule.h"
#include "vtkAlgorithm.h"

#include <string> // for the last entry directory

class vtkImageData;
class vtkMultiProcessController;

class RAFFILTERS_EXPORT vtkRAFStoreWriter : public vtkAlgorithm
{
public:
  static vtkRAFStoreWriter* New();
  vtkTypeMacro(vtkRAFStoreWriter, vtkAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Encodings
  {
    FLOAT32 = 0,
    PNG16 = 1,
    PNG8 = 2,
    GMM = 3,
    GMM_FIXED = 4,
    KDE = 5,
    PNG16_LOG = 6,
    PNG_LIGHT = 7,
    PNG_DEPTH = 8
  };

  ///@{
  /// The store directory to write (conventionally NAME.raf).
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// The payload encoding (default: the options table's, PNG_DEPTH, which codes each bin's
  /// optical depth front to back, 16.0x-111.5x smaller than FLOAT32 on real volumes at zlib
  /// level 6 without depth channels and within 2/255 of it under opacity factors 0.2-2,
  /// png16-log with depth channels;
  /// FLOAT32 is lossless; PNG16_LOG quantises uniformly in ln(value); PNG_LIGHT codes F and T on
  /// a curve of the light; docs/format.md) and its parameters as a JSON object (empty: the
  /// encoding's defaults).
  vtkSetClampMacro(Encoding, int, FLOAT32, PNG_DEPTH);
  vtkGetMacro(Encoding, int);
  vtkSetStringMacro(EncodingParameters);
  vtkGetStringMacro(EncodingParameters);
  ///@}

  ///@{
  /// Entry numbering: time step (-1: from the input's time), view, and time (NaN, the default:
  /// the input's data time, or the time step).
  vtkSetMacro(TimeStep, int);
  vtkGetMacro(TimeStep, int);
  vtkSetMacro(View, int);
  vtkGetMacro(View, int);
  vtkSetMacro(Time, double);
  vtkGetMacro(Time, double);
  ///@}

  ///@{
  /// Add the entry to an existing store (created when missing) instead of writing a new one.
  vtkSetMacro(Append, bool);
  vtkGetMacro(Append, bool);
  vtkBooleanMacro(Append, bool);
  /// Replace an existing store when writing a new one (never a path that is not a store).
  vtkSetMacro(Overwrite, bool);
  vtkGetMacro(Overwrite, bool);
  vtkBooleanMacro(Overwrite, bool);
  ///@}

  ///@{
  /// Name of the scalar the RAF bins, recorded as meta.json "array" (optional).
  vtkSetStringMacro(ArrayName);
  vtkGetStringMacro(ArrayName);
  ///@}

  ///@{
  /// Processes holding rows of the image; defaults to the global controller.
  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);
  ///@}

  /// Updates the input and writes the entry; returns 1 on success (on every process).
  virtual int Write();

  /// The entry directory written by the last successful Write() (process 0; empty elsewhere).
  const char* GetLastEntryDirectory() const { return this->LastEntryDirectory.c_str(); }

  vtkTypeBool ProcessRequest(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

protected:
  vtkRAFStoreWriter();
  ~vtkRAFStoreWriter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  /// Plain VTK pipelines: Update() on the writer writes too.
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*);
  /// Gathers the rows of `input` to process 0 and writes them there; 1 on success everywhere.
  int WriteImage(vtkImageData* input, vtkInformation* inInfo);

  char* FileName = nullptr;
  int Encoding; ///< the options table's default encoding (set by the constructor)
  char* EncodingParameters = nullptr;
  int TimeStep = -1;
  int View = 0;
  double Time;
  bool Append = false;
  bool Overwrite = false;
  char* ArrayName = nullptr;
  vtkMultiProcessController* Controller = nullptr;
  std::string LastEntryDirectory;

private:
  vtkRAFStoreWriter(const vtkRAFStoreWriter&) = delete;
  void operator=(const vtkRAFStoreWriter&) = delete;
};

#endif
