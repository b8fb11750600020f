/**
 * @class   vtkRayAttenuationFunction
 * @brief   ray attenuation function (per-pixel, per-bin light contribution) of a volume
 *
 * For every pixel of a W x H camera image and each of N uniform bins of a scalar, the fraction of
 * the pixel's light that the samples of that bin contributed (F), the transmittance left after the
 * ray (T), and optionally the first depth moment (D) and the optical depth per bin (Tau), exactly
 * as `raf-conventions.md` defines them. Stored instead of the volume, the RAF lets a user recolour
 * and re-weight opacities later. In OutputMode DVR the same sampler renders ground-truth direct
 * volume rendering (premultiplied RGB and T) with a colour transfer function.
 *
 * Input: vtkImageData (any decomposition over the processes, several image blocks of a
 * composite dataset per process), or any dataset ParaView can resample (resampled to image data
 * first; SamplingDimensions), with a point scalar array chosen by SetInputArrayToProcess (component
 * `Component`, or the magnitude when it is -1). Output: a 2D vtkImageData of W x H points with
 * point arrays `attenuation` (N components, float32), `transmittance`, optionally `depth_moment`
 * and `optical_depth` (N components), or `rgb` and `transmittance` in DVR mode. VTK rows run
 * bottom to top (field data `raf_row_order`), so the image is upright in a render view.
 *
 * The mathematics lives in the VTK-free core (Library/Core); this class adapts VTK data to it
 * and spreads image rows over threads with vtkSMPTools (the STDThread backend is selected unless
 * VTK_SMP_BACKEND_IN_USE names another one).
 */
#ifndef vtkRayAttenuationFunction_h
#define vtkRayAttenuationFunction_h

#include "RAFFiltersModule.h"
#include "vtkImageAlgorithm.h"
#include "vtkSmartPointer.h"

#include <memory>
#include <vector>

class vtkColorTransferFunction;
class vtkMultiProcessController;
class vtkPiecewiseFunction;
struct vtkRAFScalarField;
namespace raf
{
struct LocalBlock;
struct RafRequest;
}

class RAFFILTERS_EXPORT vtkRayAttenuationFunction : public vtkImageAlgorithm
{
public:
  static vtkRayAttenuationFunction* New();
  vtkTypeMacro(vtkRayAttenuationFunction, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum OutputModes
  {
    RAF = 0,
    DVR = 1
  };
  enum CameraModes
  {
    DEFAULT_VIEW = 0, ///< reset-camera view of the data, then Azimuth/Elevation/Zoom
    EXPLICIT = 1      ///< Position, FocalPoint, ViewUp, ViewAngle, Parallel* as given
  };

  ///@{
  /// RAF (default) or ground-truth DVR.
  vtkSetClampMacro(OutputMode, int, RAF, DVR);
  vtkGetMacro(OutputMode, int);
  ///@}

  ///@{
  /// Number of scalar bins N, 1..256 (default 16). Values outside the range make RequestData fail
  /// with an error rather than being clamped silently.
  vtkSetMacro(NumberOfBins, int);
  vtkGetMacro(NumberOfBins, int);
  ///@}

  ///@{
  /// Component of the input array to bin; -1 (or the number of components, as ParaView's
  /// component domain has it) bins the magnitude. Default 0.
  vtkSetMacro(Component, int);
  vtkGetMacro(Component, int);
  ///@}

  ///@{
  /// When off (default) the bins span the global finite range of the array; when on, ScalarRange.
  vtkSetMacro(UseCustomRange, bool);
  vtkGetMacro(UseCustomRange, bool);
  vtkBooleanMacro(UseCustomRange, bool);
  vtkSetVector2Macro(ScalarRange, double);
  vtkGetVector2Macro(ScalarRange, double);
  ///@}

  ///@{
  /// Output image size W x H in pixels (default 512 x 512).
  vtkSetVector2Macro(ImageSize, int);
  vtkGetVector2Macro(ImageSize, int);
  ///@}

  ///@{
  /// Camera. CameraMode DEFAULT_VIEW (default) looks at the data as ParaView's reset camera does,
  /// turned by Azimuth and Elevation (degrees) and scaled by Zoom; EXPLICIT uses the VTK fields.
  vtkSetClampMacro(CameraMode, int, DEFAULT_VIEW, EXPLICIT);
  vtkGetMacro(CameraMode, int);
  vtkSetVector3Macro(Position, double);
  vtkGetVector3Macro(Position, double);
  vtkSetVector3Macro(FocalPoint, double);
  vtkGetVector3Macro(FocalPoint, double);
  vtkSetVector3Macro(ViewUp, double);
  vtkGetVector3Macro(ViewUp, double);
  vtkSetMacro(ViewAngle, double);
  vtkGetMacro(ViewAngle, double);
  vtkSetMacro(ParallelProjection, bool);
  vtkGetMacro(ParallelProjection, bool);
  vtkBooleanMacro(ParallelProjection, bool);
  vtkSetMacro(ParallelScale, double);
  vtkGetMacro(ParallelScale, double);
  vtkSetMacro(Azimuth, double);
  vtkGetMacro(Azimuth, double);
  vtkSetMacro(Elevation, double);
  vtkGetMacro(Elevation, double);
  vtkSetMacro(Zoom, double);
  vtkGetMacro(Zoom, double);
  ///@}

  ///@{
  /// Sample distance dt in world units; 0 (default) means half the smallest grid spacing.
  vtkSetMacro(SampleDistance, double);
  vtkGetMacro(SampleDistance, double);
  /// Opacity unit distance u of the correction alpha = 1 - (1 - a)^(dt/u) (default 1).
  vtkSetMacro(OpacityUnitDistance, double);
  vtkGetMacro(OpacityUnitDistance, double);
  ///@}

  ///@{
  /// Opacity transfer function a(v). Without one, a ramp from 0 to 1 over the scalar range.
  virtual void SetOpacityFunction(vtkPiecewiseFunction*);
  vtkGetObjectMacro(OpacityFunction, vtkPiecewiseFunction);
  ///@}

  ///@{
  /// Colour transfer function for DVR mode (evaluated at each sample's value). Without one, grey.
  virtual void SetColorFunction(vtkColorTransferFunction*);
  vtkGetObjectMacro(ColorFunction, vtkColorTransferFunction);
  ///@}

  ///@{
  /// In DVR mode, hold each bin's colour constant at the colour function's value at the bin
  /// centre (off by default: colour of each sample's value). With it on, reconstruction from the
  /// RAF with the same bin colours equals DVR exactly.
  vtkSetMacro(PerBinColors, bool);
  vtkGetMacro(PerBinColors, bool);
  vtkBooleanMacro(PerBinColors, bool);
  ///@}

  ///@{
  /// Optional channels: depth_moment D(k) and optical_depth Tau(k). Off by default.
  vtkSetMacro(ComputeDepthMoment, bool);
  vtkGetMacro(ComputeDepthMoment, bool);
  vtkBooleanMacro(ComputeDepthMoment, bool);
  vtkSetMacro(ComputeOpticalDepth, bool);
  vtkGetMacro(ComputeOpticalDepth, bool);
  vtkBooleanMacro(ComputeOpticalDepth, bool);
  /// The optical-depth moments (docs/conventions.md item 18): point arrays
  /// optical_depth_moment1 = sum tau w and optical_depth_moment2 = sum tau w^2 per bin (w the
  /// sample's view depth minus field data raf_moment_origin), also per depth layer; implies
  /// optical_depth. Off by default.
  vtkSetMacro(ComputeOpticalDepthMoments, bool);
  vtkGetMacro(ComputeOpticalDepthMoments, bool);
  vtkBooleanMacro(ComputeOpticalDepthMoments, bool);
  ///@}

  ///@{
  /// Depth layers L (1..64, default 1 = none; RAF mode only): with L > 1 the output also holds
  /// the interval RAF of each of L depth intervals of every pixel's ray, closed where the
  /// log(1 + accumulated optical depth) reaches l / L of the pixel's total (docs/conventions.md
  /// item 16), as point arrays layer_NN_attenuation, layer_NN_transmittance (and
  /// layer_NN_depth_moment, layer_NN_optical_depth, layer_NN_optical_depth_moment1/2 with
  /// those channels), NN = 00 front, and the L + 1 fractions
  /// 0, 1/L, ..., 1 as field data raf_layer_boundaries. The plain arrays
  /// stay the RAF of the whole ray, which the layers compose to.
  vtkSetClampMacro(DepthLayers, int, 1, 64);
  vtkGetMacro(DepthLayers, int);
  ///@}

  ///@{
  /// Opacity modulation per bin (contract section 9): the optical depth of every sample in bin k
  /// is multiplied by factor k >= 0. No factors (the default) means no modulation; otherwise
  /// there must be one per bin. Used to render the ground truth of a modulated RAF.
  void AddBinOpacityScale(double factor);
  void ClearBinOpacityScales();
  int GetNumberOfBinOpacityScales() const { return static_cast<int>(this->BinOpacityScales.size()); }
  double GetBinOpacityScale(int k) const { return this->BinOpacityScales.at(static_cast<std::size_t>(k)); }
  ///@}

  ///@{
  /// Threads for the ray loop; 0 (default) lets vtkSMPTools use every core.
  vtkSetMacro(NumberOfThreads, int);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  ///@{
  /// Requests whose output arrays would exceed this many bytes fail with a message stating the
  /// memory they need (default 8 GiB).
  vtkSetMacro(MaximumOutputBytes, double);
  vtkGetMacro(MaximumOutputBytes, double);
  ///@}

  ///@{
  /// Requests whose rays could take more samples than this (the volume's diagonal over the
  /// sample distance) fail before any sampling (default 1e6; docs/conventions.md).
  vtkSetMacro(MaximumSamplesPerRay, double);
  vtkGetMacro(MaximumSamplesPerRay, double);
  ///@}

  ///@{
  /// How the processes' interval attenuation functions are composited (each process renders
  /// only its piece of the volume): TWO_THREE_SWAP (default; Yu, Wang, Ma SC08), DIRECT_SEND,
  /// or GATHER to process 0 (the naive baseline). All give the same image.
  enum CompositeStrategies
  {
    TWO_THREE_SWAP = 0,
    DIRECT_SEND = 1,
    GATHER = 2
  };
  vtkSetClampMacro(CompositeStrategy, int, TWO_THREE_SWAP, GATHER);
  vtkGetMacro(CompositeStrategy, int);
  ///@}

  ///@{
  /// Boundary exchange for pieces that do not share their boundary points (simulation blocks):
  /// AUTOMATIC (default: when the pieces tile the whole extent without sharing points), OFF, ON.
  enum BoundaryExchangeModes
  {
    AUTOMATIC = 0,
    OFF = 1,
    ON = 2
  };
  vtkSetClampMacro(BoundaryExchange, int, AUTOMATIC, ON);
  vtkGetMacro(BoundaryExchange, int);
  ///@}

  ///@{
  /// Synchronous sends (MPI_Issend) in all exchanges: slower, proves the exchange deadlock-free.
  vtkSetMacro(SynchronousSends, bool);
  vtkGetMacro(SynchronousSends, bool);
  vtkBooleanMacro(SynchronousSends, bool);
  ///@}

  ///@{
  /// Take the pieces as the upstream holds them (off by default). Off, every process asks its
  /// input for piece rank of size, as any parallel filter does, and takes whatever
  /// decomposition arrives (shared, disjoint or overlapping pieces, ghost layers, several image
  /// blocks, empty processes). On, it asks for the whole extent without EXACT_EXTENT, so that a
  /// producer holding a simulation's block (Catalyst) hands it over uncropped; only for
  /// producers that hold their data (a source would then compute the whole volume on every
  /// process, which is refused as an overlap).
  vtkSetMacro(PiecesAsGiven, bool);
  vtkGetMacro(PiecesAsGiven, bool);
  vtkBooleanMacro(PiecesAsGiven, bool);
  ///@}

  ///@{
  /// The layout is agreed already (off by default; not a GUI property): set by the in-situ
  /// adaptor, which has gathered and checked every rank's block before the step. Every
  /// process's input is then one image piece (or an empty image) of the pipeline's whole
  /// extent, and the filter skips its own collective checks of what the inputs are (whether to
  /// resample, the whole extent of all pieces); the pieces' geometry is still agreed by the
  /// computation itself, in its first round. An input that is not image data is an error then.
  vtkSetMacro(LayoutAgreed, bool);
  vtkGetMacro(LayoutAgreed, bool);
  vtkBooleanMacro(LayoutAgreed, bool);
  ///@}

  ///@{
  /// Inputs that are not image data (unstructured, rectilinear and structured grids, polydata,
  /// AMR, multiblock data with such leaves) are resampled to image data first
  /// (vtkPResampleToImage over the input's bounds). Points per axis of that image; 0 (default)
  /// on an axis chooses it so that the image has about as many points as the input, spaced
  /// evenly over the bounds. See docs/insitu.md for cost and accuracy.
  vtkSetVector3Macro(SamplingDimensions, int);
  vtkGetVector3Macro(SamplingDimensions, int);
  ///@}

  /// The sampling dimensions the last resampling of a non-image input used (0 0 0: none).
  vtkGetVector3Macro(LastSamplingDimensions, int);

  ///@{
  /// Controller of the processes that hold the pieces; defaults to the global controller.
  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);
  ///@}

  ///@{
  /// Figures of the last execution: samples taken, wall time of the whole RequestData and of the
  /// ray loop alone (seconds), and the threads used.
  vtkGetMacro(LastSampleCount, double);
  vtkGetMacro(LastTotalTime, double);
  vtkGetMacro(LastSamplingTime, double);
  vtkGetMacro(LastExchangeTime, double);
  vtkGetMacro(LastCompositingTime, double);
  vtkGetMacro(LastBytesSent, double);
  vtkGetMacro(LastNumberOfThreads, int);
  ///@}

  vtkMTimeType GetMTime() override;

protected:
  vtkRayAttenuationFunction();
  ~vtkRayAttenuationFunction() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int OutputMode = RAF;
  int NumberOfBins = 16;
  int Component = 0;
  bool UseCustomRange = false;
  double ScalarRange[2] = { 0.0, 1.0 };
  int ImageSize[2] = { 512, 512 };
  int CameraMode = DEFAULT_VIEW;
  double Position[3] = { 0.0, 0.0, 1.0 };
  double FocalPoint[3] = { 0.0, 0.0, 0.0 };
  double ViewUp[3] = { 0.0, 1.0, 0.0 };
  double ViewAngle = 30.0;
  bool ParallelProjection = false;
  double ParallelScale = 1.0;
  double Azimuth = 0.0;
  double Elevation = 0.0;
  double Zoom = 1.0;
  double SampleDistance = 0.0;
  double OpacityUnitDistance = 1.0;
  bool PerBinColors = false;
  bool ComputeDepthMoment = false;
  int DepthLayers = 1;
  bool ComputeOpticalDepth = false;
  bool ComputeOpticalDepthMoments = false;
  int NumberOfThreads = 0;
  double MaximumOutputBytes = 8.0 * 1024.0 * 1024.0 * 1024.0;
  double MaximumSamplesPerRay = 1.0e6;
  std::vector<double> BinOpacityScales;
  vtkPiecewiseFunction* OpacityFunction = nullptr;
  vtkColorTransferFunction* ColorFunction = nullptr;
  vtkMultiProcessController* Controller = nullptr;

  double LastSampleCount = 0.0;
  double LastTotalTime = 0.0;
  double LastSamplingTime = 0.0;
  double LastExchangeTime = 0.0;
  double LastCompositingTime = 0.0;
  double LastBytesSent = 0.0;
  int LastNumberOfThreads = 0;
  int CompositeStrategy = 0;
  int BoundaryExchange = 0;
  bool SynchronousSends = false;
  bool PiecesAsGiven = false;
  bool LayoutAgreed = false;
  int SamplingDimensions[3] = { 0, 0, 0 };
  int LastSamplingDimensions[3] = { 0, 0, 0 };

private:
  /// The compositor of the last execution with its communicator: kept, so that repeated
  /// executions (every triggered step in situ) reuse its buffers instead of allocating them.
  struct KeptCompositor;
  std::unique_ptr<KeptCompositor> Kept;

  vtkRayAttenuationFunction(const vtkRayAttenuationFunction&) = delete;
  void operator=(const vtkRayAttenuationFunction&) = delete;

  int Execute(vtkInformationVector** inputVector, vtkInformationVector* outputVector);
  /// One image piece as the core sees it (throws on bad input); ghost layers marked in
  /// vtkGhostType are left to the pieces that own them.
  void DescribePiece(vtkImageData* input, raf::LocalBlock& block, vtkRAFScalarField& field);
  /// This process's image pieces of the input: the image itself, the image leaves of a
  /// composite dataset, or (any other input) its resampling to image data. Collective.
  void CollectPieces(vtkDataObject* input, vtkInformation* inInfo,
    std::vector<vtkSmartPointer<vtkImageData>>& pieces, int whole[6]);
  /// The properties as a request of the core (throws on bad properties).
  void DescribeRequest(raf::RafRequest& request);
};

#endif
