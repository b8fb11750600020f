/**
 * @class   vtkRAFRecolor
 * @brief   the image of a ray attenuation function with new colours (and opacities), no volume
 *
 * Input: a RAF image as vtkRayAttenuationFunction or vtkRAFStoreReader output it (point arrays
 * `attenuation` (N components) and `transmittance`, optionally `depth_moment` and
 * `optical_depth`; field data `raf_range`, and `raf_opacity` for a new opacity function).
 * Output: the same image grid with `colors` (unsigned char RGB, `round(clamp(c) * 255)`, the
 * active scalars, to be shown as they are) and `reconstruction` (float RGB in [0, 1]), plus the
 * modulated `transmittance`: I = sum_k C(k) F'(k) + T' B (contract sections 8 and 9), exactly
 * as raf.reconstruct computes it. C(k) is LookupTable at the bin centres (evaluated
 * continuously, not through a discretized table); F', T' are the RAF itself, or a modulated RAF
 * (OpacityModulation: per-bin factors, or factors derived from a new opacity function) by
 * Method. The mathematics is in Library/Core/rafReconstruction.
 */
#ifndef vtkRAFRecolor_h
#define vtkRAFRecolor_h

#include "RAFFiltersModule.h"
#include "vtkImageAlgorithm.h"

#include <vector>

class vtkPiecewiseFunction;
class vtkScalarsToColors;

class RAFFILTERS_EXPORT vtkRAFRecolor : public vtkImageAlgorithm
{
public:
  static vtkRAFRecolor* New();
  vtkTypeMacro(vtkRAFRecolor, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The colour map C(v), evaluated at the bin centres. Without one, grey levels from black at
  /// the first bin to white at the last.
  virtual void SetLookupTable(vtkScalarsToColors*);
  vtkGetObjectMacro(LookupTable, vtkScalarsToColors);
  ///@}

  enum OpacityModulations
  {
    NONE = 0,        ///< the RAF as it is
    BIN_FACTORS = 1, ///< BinOpacityScales, one factor per bin
    NEW_OPACITY = 2  ///< factors from OpacityFunction against the RAF's own opacity
  };
  vtkSetClampMacro(OpacityModulation, int, NONE, NEW_OPACITY);
  vtkGetMacro(OpacityModulation, int);

  ///@{
  /// Per-bin opacity factors s_k >= 0 (alpha' = 1 - (1 - alpha)^s_k), bin 0 first.
  void AddBinOpacityScale(double factor);
  void ClearBinOpacityScales();
  ///@}

  ///@{
  /// The new opacity function (OpacityModulation NEW_OPACITY).
  virtual void SetOpacityFunction(vtkPiecewiseFunction*);
  vtkGetObjectMacro(OpacityFunction, vtkPiecewiseFunction);
  ///@}

  /// 0 auto (the best the channels allow), 1 layers, 2 depth, 3 consistent, 4 layered (each
  /// layer_NN_ interval on its own: the spread model when every layer has optical_depth and
  /// optical_depth_moment1/2, else the best of 1-3; composed exactly).
  vtkSetClampMacro(Method, int, 0, 4);
  vtkGetMacro(Method, int);

  vtkSetVector3Macro(Background, double);
  vtkGetVector3Macro(Background, double);

  vtkMTimeType GetMTime() override;

protected:
  vtkRAFRecolor();
  ~vtkRAFRecolor() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  vtkScalarsToColors* LookupTable = nullptr;
  vtkPiecewiseFunction* OpacityFunction = nullptr;
  int OpacityModulation = NONE;
  std::vector<double> BinOpacityScales;
  int Method = 0;
  double Background[3] = { 0.0, 0.0, 0.0 };

private:
  vtkRAFRecolor(const vtkRAFRecolor&) = delete;
  void operator=(const vtkRAFRecolor&) = delete;
  void Execute(vtkImageData* input, vtkImageData* output);
};

#endif
