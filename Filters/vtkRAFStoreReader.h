/**
 * @class   vtkRAFStoreReader
 * @brief   reads one entry of a RAF store (docs/format.md) as a 2D image
 *
 * FileName is a store's raf.json (or its directory), or an entry's meta.json (or its
 * directory). The output is the entry's image as the RayAttenuation filter makes it: W x H
 * points with point arrays `attenuation` (N components), `transmittance`, and, when the entry
 * holds them, `depth_moment`, `optical_depth`, `ground_truth_rgb` and
 * `ground_truth_transmittance`; every encoding (float32, png16, png8, gmm, gmm-fixed, kde) is
 * decoded to float32. VTK rows run bottom to top (field data `raf_row_order` =
 * "bottom_to_top"), so the image is upright in a render view; the store keeps row 0 at the top.
 * Field data as the filter's: `raf_bins`, `raf_range`, `raf_image_size`, `raf_rows`, and, when
 * the metadata has them, `raf_camera` (position, focal point, view up, view angle, parallel
 * projection, parallel scale), `raf_sampling` (sample and unit distance), `raf_opacity` ([v, a]
 * tuples); plus `raf_time_step`, `raf_view`, `raf_time`, `raf_encoding` and `raf_meta` (the
 * entry's meta.json text). A layered entry (docs/format.md, "Depth layers") also gives its
 * layers as the filter's DepthLayers does: point arrays `layer_NN_attenuation`,
 * `layer_NN_transmittance` (and the entry's channels), front first, and `raf_layer_boundaries`,
 * so that RAF Recolor's `layered` method and the store writer take them.
 *
 * Which entry: View selects the view (-1, the default, takes the lowest the store holds).
 * TimeStep selects a time step; -1 (the default) follows the pipeline's time: the reader
 * announces the times of that view's entries as TIME_STEPS, and reads the entry with the
 * largest time not after the requested one (the first entry before every time).
 *
 * The store library (Library/Store, raf_io) does the reading; every problem it finds (a damaged
 * PNG, a NaN in a float payload, an unknown version) becomes one vtkErrorMacro naming the file
 * and the entry, and the request fails.
 */
#ifndef vtkRAFStoreReader_h
#define vtkRAFStoreReader_h

#include "RAFFiltersModule.h"
#include "vtkImageAlgorithm.h"

class RAFFILTERS_EXPORT vtkRAFStoreReader : public vtkImageAlgorithm
{
public:
  static vtkRAFStoreReader* New();
  vtkTypeMacro(vtkRAFStoreReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// raf.json, meta.json, or the directory holding one of them.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// The store time step to read; -1 (default) follows the pipeline time.
  vtkSetMacro(TimeStep, int);
  vtkGetMacro(TimeStep, int);
  ///@}

  ///@{
  /// The view to read; -1 (default) is the lowest view of the store.
  vtkSetMacro(View, int);
  vtkGetMacro(View, int);
  ///@}

  ///@{
  /// Also output the ground-truth arrays when the entry has them (default on).
  vtkSetMacro(ReadGroundTruth, bool);
  vtkGetMacro(ReadGroundTruth, bool);
  vtkBooleanMacro(ReadGroundTruth, bool);
  ///@}

  /// 1 when `name` is a raf.json of a RAF store or a meta.json of a RAF entry (or a directory
  /// holding one): what ParaView's reader factory asks before offering this reader.
  virtual int CanReadFile(const char* name);

  ///@{
  /// What the store holds, after UpdateInformation(): its distinct time steps and views.
  int GetNumberOfTimeSteps();
  int GetTimeStepValue(int i);
  int GetNumberOfViews();
  int GetViewValue(int i);
  ///@}

protected:
  vtkRAFStoreReader();
  ~vtkRAFStoreReader() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  int TimeStep = -1;
  int View = -1;
  bool ReadGroundTruth = true;

private:
  vtkRAFStoreReader(const vtkRAFStoreReader&) = delete;
  void operator=(const vtkRAFStoreReader&) = delete;

  struct vtkInternals;
  vtkInternals* Internals;
};

#endif
