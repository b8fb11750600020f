#include "vtkRayAttenuationFunction.h"

#include "vtkCellData.h"
#include "vtkCompositeDataIterator.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataSet.h"
#include "vtkDataSetAttributes.h"
#include "vtkPResampleToImage.h"
#include "vtkPolyData.h"
#include "vtkRAFOutputPresentation.h"
#include "vtkUniformGridAMR.h"
#include "vtkUnsignedCharArray.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkExtentTranslator.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMPI.h"
#include "vtkMPICommunicator.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"

#include "vtkRAFOutputFields.h"

#include "rafCamera.h"
#include "rafDistributedRaf.h"
#include "rafRenderer.h"
#include "rafResultFields.h"
#include "rafScalarField.h"
#include "rafScalarRange.h"
#include "rafTransferFunction.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

vtkStandardNewMacro(vtkRayAttenuationFunction);
vtkCxxSetObjectMacro(vtkRayAttenuationFunction, OpacityFunction, vtkPiecewiseFunction);
vtkCxxSetObjectMacro(vtkRayAttenuationFunction, ColorFunction, vtkColorTransferFunction);
vtkCxxSetObjectMacro(vtkRayAttenuationFunction, Controller, vtkMultiProcessController);

namespace
{
using Clock = std::chrono::steady_clock;

/// Row chunks of the ray loop: progress is reported (and an abort honoured) after each, so at
/// least every 2 % of the rays.
constexpr int ProgressChunks = 50;
/// The part of the progress range the ray loop takes; compositing and the output follow.
constexpr double ProgressRenderStart = 0.02;
constexpr double ProgressRenderEnd = 0.95;
/// What an abort throws; every rank's error message carries it after the collective agreement,
/// so all ranks recognise an abort (and none takes it for a failure).
constexpr const char* AbortMarker = "RAF: execution aborted";

double seconds(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double>(b - a).count();
}

/// VTK array type -> core scalar type; false for types the core does not read directly.
bool coreType(int vtkType, raf::ScalarType& t)
{
  switch (vtkType)
  {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
      t = raf::ScalarType::Int8;
      return true;
    case VTK_UNSIGNED_CHAR:
      t = raf::ScalarType::UInt8;
      return true;
    case VTK_SHORT:
      t = raf::ScalarType::Int16;
      return true;
    case VTK_UNSIGNED_SHORT:
      t = raf::ScalarType::UInt16;
      return true;
    case VTK_INT:
      t = raf::ScalarType::Int32;
      return true;
    case VTK_UNSIGNED_INT:
      t = raf::ScalarType::UInt32;
      return true;
    case VTK_LONG:
    case VTK_LONG_LONG:
    case VTK_ID_TYPE:
      if (sizeof(long) != 8 && vtkType == VTK_LONG)
      {
        return false;
      }
      t = raf::ScalarType::Int64;
      return true;
    case VTK_UNSIGNED_LONG:
    case VTK_UNSIGNED_LONG_LONG:
      if (sizeof(unsigned long) != 8 && vtkType == VTK_UNSIGNED_LONG)
      {
        return false;
      }
      t = raf::ScalarType::UInt64;
      return true;
    case VTK_FLOAT:
      t = raf::ScalarType::Float32;
      return true;
    case VTK_DOUBLE:
      t = raf::ScalarType::Float64;
      return true;
    default:
      return false;
  }
}

}

/// The scalar the filter bins, as the core reads it: the array itself when it has one component
/// in a contiguous layout (zero copy), otherwise the chosen component or the magnitude, copied
/// (raf::extractScalar, as the in-situ adaptor takes it from a simulation's memory).
struct vtkRAFScalarField
{
  raf::ScalarType type = raf::ScalarType::Float64;
  const void* values = nullptr;
  std::vector<unsigned char> storage;
  std::vector<double> copy; ///< arrays without a standard memory layout, through GetComponent
  double finiteMin = std::numeric_limits<double>::infinity();
  double finiteMax = -std::numeric_limits<double>::infinity();
};

namespace
{
void extractScalar(vtkDataArray* array, int component, vtkRAFScalarField& field, bool findRange = true)
{
  const int nc = array->GetNumberOfComponents();
  const vtkIdType n = array->GetNumberOfTuples();
  if (nc > 1 && component == nc)
  {
    component = -1; // ParaView's component domain numbers the magnitude after the components
  }
  if (component >= nc || component < -1)
  {
    std::ostringstream msg;
    msg << "component " << component << " does not exist: array '" << array->GetName()
        << "' has " << nc << " component(s) (use -1, or " << nc << ", for the magnitude)";
    throw std::invalid_argument(msg.str());
  }
  raf::ScalarType type;
  if (array->HasStandardMemoryLayout() && coreType(array->GetDataType(), type))
  {
    raf::ArrayView view;
    view.type = type;
    view.data = array->GetVoidPointer(0);
    view.components = nc;
    view.memory[0] = view.dims[0] = n;
    view.memory[1] = view.dims[1] = view.memory[2] = view.dims[2] = 1;
    const raf::ScalarField s = raf::extractScalar(view, component, field.storage);
    field.type = s.type;
    field.values = s.values;
  }
  else
  {
    field.copy.resize(static_cast<std::size_t>(n));
    for (vtkIdType i = 0; i < n; ++i)
    {
      if (component >= 0)
      {
        field.copy[i] = array->GetComponent(i, component);
      }
      else
      {
        double s = 0.0;
        for (int c = 0; c < nc; ++c)
        {
          const double v = array->GetComponent(i, c);
          s += v * v;
        }
        field.copy[i] = std::sqrt(s);
      }
    }
    field.type = raf::ScalarType::Float64;
    field.values = field.copy.data();
  }
  // Finite range of what will be sampled (docs/conventions.md item 1), unless the caller takes
  // it over a part (the owned points of a piece with ghost layers).
  if (findRange)
  {
    raf::widenFiniteRange(field.type, field.values, n, field.finiteMin, field.finiteMax);
  }
}

/// vtkPiecewiseFunction -> the contract's piecewise-linear a(v). Nodes with midpoint 0.5 and
/// sharpness 0 are exactly linear; other nodes are resampled (docs/conventions.md item 6).
raf::OpacityFunction toCore(vtkPiecewiseFunction* f, bool& resampled)
{
  resampled = false;
  const int n = f->GetSize();
  if (n < 1)
  {
    throw std::invalid_argument("the opacity transfer function has no control points");
  }
  std::vector<std::array<double, 2>> pts;
  double node[4];
  for (int i = 0; i < n; ++i)
  {
    f->GetNodeValue(i, node);
    if (i + 1 < n && (node[2] != 0.5 || node[3] != 0.0))
    {
      resampled = true;
    }
  }
  for (int i = 0; i < n; ++i)
  {
    f->GetNodeValue(i, node);
    pts.push_back({ node[0], node[1] });
    if (resampled && i + 1 < n)
    {
      double next[4];
      f->GetNodeValue(i + 1, next);
      for (int j = 1; j < 256; ++j)
      {
        const double x = node[0] + (next[0] - node[0]) * j / 256.0;
        pts.push_back({ x, f->GetValue(x) });
      }
    }
  }
  return raf::OpacityFunction(pts);
}

/// vtkColorTransferFunction -> piecewise-linear RGB points. Linear RGB interpolation with
/// default midpoints is taken exactly; any other colour space or midpoint is resampled at 256
/// points per interval through VTK's own evaluation.
void colorPoints(vtkColorTransferFunction* given, std::vector<double>& xs,
  std::vector<raf::ColorFunction::RGB>& rgb)
{
  // ParaView's colour maps (vtkDiscretizableColorTransferFunction) answer GetColor from a table
  // of 256 steps when discretized; the DVR takes the continuous function, as volume rendering
  // does: a plain copy of the nodes, colour space and HSV wrap.
  vtkNew<vtkColorTransferFunction> plain;
  plain->DeepCopy(given);
  vtkColorTransferFunction* f = plain;
  const int n = f->GetSize();
  if (n < 1)
  {
    throw std::invalid_argument("the colour transfer function has no control points");
  }
  bool exact = f->GetColorSpace() == VTK_CTF_RGB;
  double node[6];
  for (int i = 0; i + 1 < n && exact; ++i)
  {
    f->GetNodeValue(i, node);
    exact = node[4] == 0.5 && node[5] == 0.0;
  }
  xs.clear();
  rgb.clear();
  for (int i = 0; i < n; ++i)
  {
    f->GetNodeValue(i, node);
    xs.push_back(node[0]);
    rgb.push_back({ node[1], node[2], node[3] });
    if (!exact && i + 1 < n)
    {
      double next[6];
      f->GetNodeValue(i + 1, next);
      for (int j = 1; j < 256; ++j)
      {
        const double x = node[0] + (next[0] - node[0]) * j / 256.0;
        double c[3];
        f->GetColor(x, c);
        xs.push_back(x);
        rgb.push_back({ c[0], c[1], c[2] });
      }
    }
  }
}

/// The MPI communicator behind a controller, or MPI_COMM_NULL (serial).
MPI_Comm mpiComm(vtkMultiProcessController* c)
{
  if (!c || c->GetNumberOfProcesses() < 2)
  {
    return MPI_COMM_NULL;
  }
  auto* comm = vtkMPICommunicator::SafeDownCast(c->GetCommunicator());
  if (!comm || !comm->GetMPIComm() || !comm->GetMPIComm()->GetHandle())
  {
    throw std::invalid_argument("the controller is not an MPI controller");
  }
  return *comm->GetMPIComm()->GetHandle();
}

/// The extent of the points a piece stands for when vtkGhostType marks ghost layers (duplicate
/// cells, else duplicate points): false when there is no ghost array. Empty when all is ghost.
bool nonGhostExtent(vtkImageData* image, raf::Extent& own)
{
  const int* e = image->GetExtent();
  const int nx = e[1] - e[0] + 1, ny = e[3] - e[2] + 1;
  int lo[3] = { e[1] + 1, e[3] + 1, e[5] + 1 }, hi[3] = { e[0] - 1, e[2] - 1, e[4] - 1 };
  // Row by row (every step in situ, so no division per element): the first and last owned
  // element of each row widen the box; `up` 1 for cells (a cell reaches its upper corner).
  auto scan = [&](const unsigned char* g, vtkIdType count, int rx, int ry, unsigned char flag, int up)
  {
    const vtkIdType rows = count / rx;
    for (vtkIdType r = 0; r < rows; ++r)
    {
      const unsigned char* row = g + r * rx;
      int first = 0, last = rx - 1;
      while (first < rx && (row[first] & flag))
      {
        ++first;
      }
      if (first == rx)
      {
        continue;
      }
      while (row[last] & flag)
      {
        --last;
      }
      const int j = static_cast<int>(r % ry), k = static_cast<int>(r / ry);
      const int p0[3] = { e[0] + first, e[2] + j, e[4] + k };
      const int p1[3] = { e[0] + last + up, e[2] + j + up, e[4] + k + up };
      for (int a = 0; a < 3; ++a)
      {
        lo[a] = std::min(lo[a], p0[a]);
        hi[a] = std::max(hi[a], p1[a]);
      }
    }
  };
  vtkUnsignedCharArray* cells = image->GetCellData()->GetGhostArray();
  vtkUnsignedCharArray* points = image->GetPointData()->GetGhostArray();
  if (cells && image->GetNumberOfCells() > 0 && cells->GetNumberOfTuples() == image->GetNumberOfCells())
  {
    const int cx = std::max(1, nx - 1), cy = std::max(1, ny - 1);
    scan(cells->GetPointer(0), cells->GetNumberOfTuples(), cx, cy, vtkDataSetAttributes::DUPLICATECELL, 1);
  }
  else if (points && points->GetNumberOfTuples() == image->GetNumberOfPoints())
  {
    scan(points->GetPointer(0), points->GetNumberOfTuples(), nx, ny, vtkDataSetAttributes::DUPLICATEPOINT, 0);
  }
  else
  {
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    own[static_cast<std::size_t>(2 * a)] = lo[a];
    own[static_cast<std::size_t>(2 * a + 1)] = std::min(hi[a], e[2 * a + 1]);
  }
  return true;
}

/// Sampling dimensions about as fine as the input: n points spread evenly over the bounds.
void automaticDimensions(const double bounds[6], double n, const int given[3], int dims[3])
{
  double len[3], volume = 1.0;
  int used = 0;
  for (int a = 0; a < 3; ++a)
  {
    len[a] = std::max(0.0, bounds[2 * a + 1] - bounds[2 * a]);
    if (len[a] > 0.0)
    {
      volume *= len[a];
      ++used;
    }
  }
  const double h = used > 0 ? std::pow(volume / std::max(1.0, n), 1.0 / used) : 1.0;
  for (int a = 0; a < 3; ++a)
  {
    dims[a] = given[a] > 0 ? given[a]
                           : std::max(2, std::min(1024, static_cast<int>(std::lround(len[a] / h)) + 1));
  }
}

/// The point array of `ds` the filter bins, by the rules DescribePiece applies to image data:
/// the array named, else the active point scalars, else the only point array.
vtkDataArray* chosenPointArray(vtkDataSet* ds, const std::string& name)
{
  vtkPointData* pd = ds->GetPointData();
  if (!name.empty())
  {
    return pd->GetArray(name.c_str());
  }
  if (pd->GetScalars())
  {
    return pd->GetScalars();
  }
  return pd->GetNumberOfArrays() == 1 ? pd->GetArray(0) : nullptr;
}

/// A point cloud (polydata: particles, vertices; probing them finds no cells) resampled to the
/// image of `dims` points over [lo, lo + (dims - 1) spacing] with a Gaussian kernel, as VTK's
/// vtkGaussianKernel weighs (sharpness 2): every image point within radius R = 2 h (h the
/// largest image spacing) of a point p takes weight exp(-(|x - p| / h)^2), and gets the
/// weighted mean of their values; image points with no point within R get 0 (outside the
/// cloud). Each process weighs its own points; the weighted sums and the weights are added
/// over the processes (so the result does not depend on how the points are spread), and each
/// process keeps its block of the image (piece rank of size, boundary points shared).
vtkSmartPointer<vtkImageData> interpolatePointCloud(vtkDataSet* local, vtkDataArray* values,
  int comps, const char* name, MPI_Comm comm, const int dims[3], const double lo[3],
  const double spacing[3], int rank, int size)
{
  const double h = std::max({ spacing[0], spacing[1], spacing[2] });
  const double R = 2.0 * h;
  const std::size_t n = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
  std::vector<double> sums(n * static_cast<std::size_t>(comps + 1), 0.0); // values..., weight
  const vtkIdType count = values ? local->GetNumberOfPoints() : 0;
  std::vector<double> v(static_cast<std::size_t>(comps));
  for (vtkIdType i = 0; i < count; ++i)
  {
    double p[3];
    local->GetPoint(i, p);
    for (int c = 0; c < comps; ++c)
    {
      v[c] = values->GetComponent(i, c);
    }
    int b[3], e[3];
    for (int a = 0; a < 3; ++a)
    {
      const double s = spacing[a] > 0.0 ? spacing[a] : 1.0;
      b[a] = std::max(0, static_cast<int>(std::ceil((p[a] - R - lo[a]) / s)));
      e[a] = std::min(dims[a] - 1, static_cast<int>(std::floor((p[a] + R - lo[a]) / s)));
    }
    for (int z = b[2]; z <= e[2]; ++z)
    {
      for (int y = b[1]; y <= e[1]; ++y)
      {
        for (int x = b[0]; x <= e[0]; ++x)
        {
          const double dx = lo[0] + x * spacing[0] - p[0], dy = lo[1] + y * spacing[1] - p[1],
                       dz = lo[2] + z * spacing[2] - p[2];
          const double r2 = dx * dx + dy * dy + dz * dz;
          if (r2 > R * R)
          {
            continue;
          }
          const double w = std::exp(-r2 / (h * h));
          double* cell = &sums[(static_cast<std::size_t>(z) * dims[1] * dims[0] +
                                 static_cast<std::size_t>(y) * dims[0] + x) *
            static_cast<std::size_t>(comps + 1)];
          for (int c = 0; c < comps; ++c)
          {
            cell[c] += w * v[c];
          }
          cell[comps] += w;
        }
      }
    }
  }
  if (comm != MPI_COMM_NULL)
  {
    MPI_Allreduce(MPI_IN_PLACE, sums.data(), static_cast<int>(sums.size()), MPI_DOUBLE, MPI_SUM,
      comm);
  }
  int whole[6] = { 0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1 }, ext[6];
  vtkNew<vtkExtentTranslator> translator;
  translator->PieceToExtentThreadSafe(rank, size, 0, whole, ext, vtkExtentTranslator::BLOCK_MODE, 0);
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetOrigin(lo[0], lo[1], lo[2]);
  image->SetSpacing(spacing[0] > 0 ? spacing[0] : 1.0, spacing[1] > 0 ? spacing[1] : 1.0,
    spacing[2] > 0 ? spacing[2] : 1.0);
  image->SetExtent(ext);
  auto out = vtkSmartPointer<vtkDoubleArray>::New();
  out->SetName(name);
  out->SetNumberOfComponents(comps);
  out->SetNumberOfTuples(image->GetNumberOfPoints());
  vtkIdType t = 0;
  for (int z = ext[4]; z <= ext[5]; ++z)
  {
    for (int y = ext[2]; y <= ext[3]; ++y)
    {
      for (int x = ext[0]; x <= ext[1]; ++x, ++t)
      {
        const double* cell = &sums[(static_cast<std::size_t>(z) * dims[1] * dims[0] +
                                     static_cast<std::size_t>(y) * dims[0] + x) *
          static_cast<std::size_t>(comps + 1)];
        for (int c = 0; c < comps; ++c)
        {
          out->SetComponent(t, c, cell[comps] > 0.0 ? cell[c] / cell[comps] : 0.0);
        }
      }
    }
  }
  image->GetPointData()->SetScalars(out);
  return image;
}

vtkSmartPointer<vtkFloatArray> newArray(const char* name, int components, vtkIdType tuples)
{
  auto a = vtkSmartPointer<vtkFloatArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  return a;
}

}

struct vtkRayAttenuationFunction::KeptCompositor
{
  MPI_Comm Comm = MPI_COMM_NULL;
  std::unique_ptr<raf::MpiCompositor> Compositor;
};

vtkRayAttenuationFunction::vtkRayAttenuationFunction()
{
  this->SetController(vtkMultiProcessController::GetGlobalController());
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

vtkRayAttenuationFunction::~vtkRayAttenuationFunction()
{
  this->SetOpacityFunction(nullptr);
  this->SetColorFunction(nullptr);
  this->SetController(nullptr);
}

vtkMTimeType vtkRayAttenuationFunction::GetMTime()
{
  vtkMTimeType t = this->Superclass::GetMTime();
  if (this->OpacityFunction)
  {
    t = std::max(t, this->OpacityFunction->GetMTime());
  }
  // The colours only enter the ground-truth DVR: editing a colour map must not recompute a RAF.
  if (this->ColorFunction && this->OutputMode == DVR)
  {
    t = std::max(t, this->ColorFunction->GetMTime());
  }
  return t;
}

void vtkRayAttenuationFunction::AddBinOpacityScale(double factor)
{
  this->BinOpacityScales.push_back(factor);
  this->Modified();
}

void vtkRayAttenuationFunction::ClearBinOpacityScales()
{
  if (!this->BinOpacityScales.empty())
  {
    this->BinOpacityScales.clear();
    this->Modified();
  }
}

int vtkRayAttenuationFunction::FillInputPortInformation(int, vtkInformation* info)
{
  // Image data is used as it is; anything else is resampled to image data (CollectPieces).
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkDataObject");
  return 1;
}

int vtkRayAttenuationFunction::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  const int w = std::max(1, this->ImageSize[0]), h = std::max(1, this->ImageSize[1]);
  int extent[6] = { 0, w - 1, 0, h - 1, 0, 0 };
  double spacing[3] = { 1.0, 1.0, 1.0 }, origin[3] = { 0.0, 0.0, 0.0 };
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  // Each process outputs the rows that compositing leaves it, not an extent the pipeline
  // chooses: the output is split by pieces, like unstructured data.
  outInfo->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  return 1;
}

int vtkRayAttenuationFunction::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // Process `piece` of `pieces` asks its input for that piece, as every parallel filter does,
  // and takes the decomposition the pipeline delivers (docs/parallel.md): upstream filters
  // that decompose collectively (vtkPResampleToImage, readers, the Catalyst producer) must all
  // see the same kind of request on every process. No EXACT_EXTENT: nothing is cropped; pieces
  // that overlap are sorted out by ownership.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  int piece = 0, pieces = 1;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()))
  {
    piece = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER());
    pieces = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES());
  }
  if (this->Controller && this->Controller->GetNumberOfProcesses() > 1)
  {
    piece = this->Controller->GetLocalProcessId();
    pieces = this->Controller->GetNumberOfProcesses();
  }
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), piece);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), pieces);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  inInfo->Remove(vtkStreamingDemandDrivenPipeline::EXACT_EXTENT());
  // The extent copied from this filter's output request is an image extent, not the input's:
  // ask as the pipeline does by default. A producer that can cut sub-extents (image sources,
  // readers) gets the piece's extent; one that cannot (vtkPResampleToImage, which decomposes
  // collectively) gets the whole extent with the piece number; so does every producer when
  // the pieces are taken as given.
  if (inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    int extent[6];
    inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent);
    if (!this->PiecesAsGiven && pieces > 1 && inInfo->Has(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT()) &&
      inInfo->Get(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT()))
    {
      int whole[6];
      std::copy(extent, extent + 6, whole);
      vtkNew<vtkExtentTranslator> translator;
      translator->PieceToExtentThreadSafe(
        piece, pieces, 0, whole, extent, vtkExtentTranslator::BLOCK_MODE, 0);
    }
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), extent, 6);
  }
  else
  {
    inInfo->Remove(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT());
  }
  return 1;
}

int vtkRayAttenuationFunction::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // An abort applies to the execution it interrupted; VTK leaves the flag set after it.
  this->SetAbortExecute(0);
  try
  {
    const int ok = this->Execute(inputVector, outputVector);
    this->UpdateProgress(1.0);
    return ok;
  }
  catch (const std::exception& e)
  {
    if (std::string(e.what()).find(AbortMarker) != std::string::npos)
    {
      // Aborted (on this rank or, agreed collectively, on another): an empty output, never a
      // partial image, and no error, since the user asked for it.
      vtkImageData::GetData(outputVector)->Initialize();
      return 1;
    }
    vtkErrorMacro(<< e.what());
    vtkImageData::GetData(outputVector)->Initialize();
    return 0;
  }
}

int vtkRayAttenuationFunction::Execute(
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  const Clock::time_point start = Clock::now();
  vtkDataObject* input = vtkDataObject::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector);
  if (!input)
  {
    throw std::invalid_argument("the filter has no input");
  }
  const MPI_Comm comm = mpiComm(this->Controller);

  // This process's image pieces (collective when the input must be resampled). Every process
  // must reach the collective steps, so local problems are carried as a message into
  // computeDistributedRaf, which makes all processes fail together.
  std::vector<vtkSmartPointer<vtkImageData>> pieces;
  int whole[6] = { 0, -1, 0, -1, 0, -1 };
  std::string localError;
  try
  {
    this->CollectPieces(input, inputVector[0]->GetInformationObject(0), pieces, whole);
  }
  catch (const std::exception& e)
  {
    localError = e.what();
    pieces.clear();
  }
  std::vector<raf::LocalBlock> blocks(std::max<std::size_t>(1, pieces.size()));
  std::vector<vtkRAFScalarField> fields(blocks.size());
  for (std::size_t p = 0; p < blocks.size(); ++p)
  {
    std::copy(whole, whole + 6, blocks[p].whole.begin());
    blocks[p].empty = true;
    if (p < pieces.size() && localError.empty())
    {
      try
      {
        this->DescribePiece(pieces[p], blocks[p], fields[p]);
      }
      catch (const std::exception& e)
      {
        localError = e.what();
        blocks[p].empty = true;
      }
    }
  }
  raf::RafRequest request;
  try
  {
    this->DescribeRequest(request);
  }
  catch (const std::exception& e)
  {
    localError = e.what();
  }
  if (comm == MPI_COMM_NULL && !localError.empty())
  {
    throw std::invalid_argument(localError);
  }
  // A local problem goes with the blocks into the computation, whose first round agrees on it
  // (every process throws the same message naming the processes): no round of its own here.
  blocks.front().error = localError;
  // Threads through vtkSMPTools (STDThread: this VTK's default backend, Sequential, ignores
  // thread counts). One parallel region per image: the workers take rows one at a time from a
  // shared counter (rows differ in cost with their rays' lengths in the volume, so a thread that
  // finishes early takes more), while this (the calling) thread reports progress and watches for
  // an abort (docs/conventions.md item 17). The ray loop itself stays untouched.
  const int requested = this->NumberOfThreads;
  this->UpdateProgress(0.0);
  raf::ParallelFor smp = [this, requested](int n, const std::function<void(int, int)>& body) -> int
  {
    vtkSMPTools::Config config(requested);
    if (!std::getenv("VTK_SMP_BACKEND_IN_USE"))
    {
      config.Backend = "STDThread";
    }
    const int chunks = std::max(1, std::min(n, ProgressChunks));
    const auto report = [this, n](long long rows)
    {
      this->UpdateProgress(ProgressRenderStart +
        (ProgressRenderEnd - ProgressRenderStart) * static_cast<double>(rows) / n);
    };
    int threads = 1;
    bool aborted = false;
    std::string error;
    vtkSMPTools::LocalScope(config,
      [&]()
      {
        threads = std::max(1, std::min(n, vtkSMPTools::GetEstimatedNumberOfThreads()));
        if (threads == 1)
        {
          // One thread: this one, in chunks with progress between them (a pool would hand the
          // rows to another thread and wake this one for nothing).
          for (int c = 0; c < chunks; ++c)
          {
            const int b0 = static_cast<int>(static_cast<long long>(n) * c / chunks);
            const int e0 = static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks);
            try
            {
              body(b0, e0);
            }
            catch (const std::exception& ex)
            {
              error = ex.what();
              return;
            }
            report(e0);
            if (this->GetAbortExecute())
            {
              aborted = true;
              return;
            }
          }
          return;
        }
        // Several threads: one pool for all rows (a pool per chunk of rows, as before, cost a
        // thread start and a barrier per chunk, where the threads waited for the slowest one:
        // 1.16x on 2 threads at 128^3, 512^2). The workers wake this thread each time a
        // progress chunk's worth of rows is done.
        std::atomic<int> next{ 0 };
        std::atomic<long long> done{ 0 };
        std::atomic<bool> stop{ false };
        std::mutex lock;
        std::condition_variable wake;
        bool finished = false;
        const auto work = [&](vtkIdType, vtkIdType)
        {
          for (int r = next.fetch_add(1); r < n && !stop.load(std::memory_order_relaxed);
               r = next.fetch_add(1))
          {
            try
            {
              body(r, r + 1);
            }
            catch (const std::exception& ex)
            {
              std::lock_guard<std::mutex> g(lock);
              if (error.empty())
              {
                error = ex.what();
              }
              stop = true;
              wake.notify_one();
              return;
            }
            const long long d = done.fetch_add(1) + 1;
            if (d * chunks / n != (d - 1) * chunks / n)
            {
              std::lock_guard<std::mutex> g(lock);
              wake.notify_one();
            }
          }
        };
        // vtkSMPTools::For blocks its caller, so it runs on a helper thread of its own; the
        // backend and thread count set by this scope are global, so the helper's For uses them.
        std::thread runner(
          [&]()
          {
            try
            {
              vtkSMPTools::For(0, threads, 1, work);
            }
            catch (const std::exception& ex)
            {
              std::lock_guard<std::mutex> g(lock);
              if (error.empty())
              {
                error = ex.what();
              }
              stop = true;
            }
            std::lock_guard<std::mutex> g(lock);
            finished = true;
            wake.notify_one();
          });
        long long reported = 0;
        std::unique_lock<std::mutex> g(lock);
        for (;;)
        {
          // (once stopped, only the end of the workers is awaited)
          wake.wait(g, [&]() { return finished || (!stop && done.load() * chunks / n > reported); });
          const long long chunk = done.load() * chunks / n;
          if (stop)
          {
            if (finished)
            {
              break;
            }
            continue;
          }
          g.unlock();
          // each chunk's progress in turn, as the single thread reports it, and no further once
          // an observer of one of them asked for an abort
          while (reported < chunk && !aborted)
          {
            ++reported;
            report(n * reported / chunks);
            if (this->GetAbortExecute())
            {
              aborted = true;
              stop = true;
            }
          }
          g.lock();
          if (finished && (aborted || reported == chunks))
          {
            break;
          }
        }
        g.unlock();
        runner.join();
      });
    if (aborted)
    {
      throw std::runtime_error(AbortMarker);
    }
    if (!error.empty())
    {
      throw std::runtime_error(error);
    }
    return threads;
  };
  // One compositor per communicator, kept between executions (a new controller makes a new one).
  raf::MpiCompositor* compositor = nullptr;
  if (comm != MPI_COMM_NULL)
  {
    if (!this->Kept)
    {
      this->Kept.reset(new KeptCompositor());
    }
    if (!this->Kept->Compositor || this->Kept->Comm != comm)
    {
      this->Kept->Compositor.reset(new raf::MpiCompositor(comm));
      this->Kept->Comm = comm;
    }
    compositor = this->Kept->Compositor.get();
  }
  raf::RafResult res = raf::computeDistributedRaf(comm, blocks, request, smp, compositor);

  // --- this process's rows of the image; VTK rows run bottom to top (conventions item 7)
  const int W = request.width, H = request.height;
  const raf::RowSpan rows = res.piece.rows;
  output->Initialize();
  output->SetOrigin(0.0, 0.0, 0.0);
  output->SetSpacing(1.0, 1.0, 1.0);
  if (rows.empty())
  {
    output->SetExtent(0, -1, 0, -1, 0, -1);
  }
  else
  {
    output->SetExtent(0, W - 1, H - rows.end, H - 1 - rows.begin, 0, 0);
  }
  const vtkIdType pixels = rows.empty() ? 0 : static_cast<vtkIdType>(W) * rows.size();
  vtkPointData* pd = output->GetPointData();
  const raf::RafImage& img = res.piece.image;
  auto flipInto = [&](const char* name, const std::vector<float>& from, int comps)
  {
    auto a = newArray(name, comps, pixels);
    float* dst = a->GetPointer(0);
    const std::size_t rowValues = static_cast<std::size_t>(W) * comps;
    for (int y = 0; y < rows.size(); ++y)
    {
      std::copy(from.begin() + static_cast<long>(rowValues * y),
        from.begin() + static_cast<long>(rowValues * (y + 1)),
        dst + rowValues * static_cast<std::size_t>(rows.size() - 1 - y));
    }
    pd->AddArray(a);
  };
  if (request.dvr)
  {
    flipInto("rgb", img.attenuation, 3);
  }
  else
  {
    flipInto("attenuation", img.attenuation, request.bins);
    if (request.depthMoment)
    {
      flipInto("depth_moment", img.depthMoment, request.bins);
    }
    if (request.opticalDepth || request.opticalDepthMoments)
    {
      flipInto("optical_depth", img.opticalDepth, request.bins);
    }
    if (request.opticalDepthMoments)
    {
      flipInto("optical_depth_moment1", img.moment1, request.bins);
      flipInto("optical_depth_moment2", img.moment2, request.bins);
    }
  }
  flipInto("transmittance", img.transmittance, 1);
  for (std::size_t l = 0; l < res.layers.size(); ++l)
  {
    char prefix[16];
    std::snprintf(prefix, sizeof(prefix), "layer_%02d_", static_cast<int>(l));
    const raf::RafImage& li = res.layers[l].image;
    flipInto((prefix + std::string("attenuation")).c_str(), li.attenuation, request.bins);
    flipInto((prefix + std::string("transmittance")).c_str(), li.transmittance, 1);
    if (request.depthMoment)
    {
      flipInto((prefix + std::string("depth_moment")).c_str(), li.depthMoment, request.bins);
    }
    if (request.opticalDepth || request.opticalDepthMoments)
    {
      flipInto((prefix + std::string("optical_depth")).c_str(), li.opticalDepth, request.bins);
    }
    if (request.opticalDepthMoments)
    {
      flipInto((prefix + std::string("optical_depth_moment1")).c_str(), li.moment1, request.bins);
      flipInto((prefix + std::string("optical_depth_moment2")).c_str(), li.moment2, request.bins);
    }
  }
  // Both modes show their transmittance first: a view coloured by it keeps its array when the
  // mode changes (no "failed to locate selected scalars"), and it shows the volume's silhouette.
  pd->SetActiveScalars("transmittance");

  // --- what was computed, for writers and for the user
  this->LastSampleCount = static_cast<double>(res.totalSamples);
  this->LastSamplingTime = res.timings.sampling;
  this->LastCompositingTime = res.timings.compositing;
  this->LastExchangeTime = res.timings.exchange;
  this->LastBytesSent = static_cast<double>(res.composite.bytesSent + res.exchange.bytesSent);
  this->LastNumberOfThreads = res.threads;
  this->LastTotalTime = seconds(start, Clock::now());
  // What was computed, as the one documented field-data struct (docs/fielddata.md).
  vtkRAFOutputFields::Write(
    output->GetFieldData(), raf::describeResult(res, request, this->LastTotalTime));
  vtkRAFHideHelperArrays(output->GetFieldData());
  // In world space where the volume is seen (no Reset Camera needed), pixel (i, j) at point
  // (i, j) of the image as before.
  {
    const auto& cam = res.camera;
    const double camera[12] = { cam.position.x, cam.position.y, cam.position.z, cam.focalPoint.x,
      cam.focalPoint.y, cam.focalPoint.z, cam.viewUp.x, cam.viewUp.y, cam.viewUp.z,
      cam.viewAngle, cam.parallelProjection ? 1.0 : 0.0, cam.parallelScale };
    double origin[3], spacing[3];
    vtkRAFPlaceImage(camera, W, H, origin, spacing);
    output->SetOrigin(origin);
    output->SetSpacing(spacing);
  }
  return 1;
}

void vtkRayAttenuationFunction::DescribePiece(
  vtkImageData* input, raf::LocalBlock& block, vtkRAFScalarField& field)
{
  input->GetOrigin(block.grid.origin);
  input->GetSpacing(block.grid.spacing);
  if (input->GetNumberOfPoints() == 0)
  {
    block.empty = true; // no data here: this piece composites as the identity
    return;
  }
  block.empty = false;

  // --- the scalar field
  int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  vtkDataArray* array = this->GetInputArrayToProcess(0, input, association);
  vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
  const std::string name = arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME())
    ? arrayInfo->Get(vtkDataObject::FIELD_NAME())
    : "";
  if (!array && name.empty())
  {
    // Nothing named (a proxy pushes an empty selection before its domain has data): take the
    // active point scalars, or the only point array there is.
    association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
    array = input->GetPointData()->GetScalars();
    if (!array && input->GetPointData()->GetNumberOfArrays() == 1)
    {
      array = input->GetPointData()->GetArray(0);
    }
  }
  if (!array)
  {
    if (!name.empty() && input->GetCellData()->GetArray(name.c_str()))
    {
      throw std::invalid_argument("array '" + name +
        "' is cell data; the RAF samples point data: apply Cell Data to Point Data first");
    }
    throw std::invalid_argument(name.empty() ? std::string("no input array is selected and the "
                                                           "input has no point scalars")
                                             : "the input has no point array named '" + name + "'");
  }
  // The association VTK reports follows the request, not where the array was found, so check
  // membership and size directly: a cell array read as points would run past its end.
  const bool inPointData = array->GetName()
    ? input->GetPointData()->GetArray(array->GetName()) == array
    : input->GetPointData()->GetScalars() == array;
  if (association != vtkDataObject::FIELD_ASSOCIATION_POINTS || !inPointData)
  {
    if (array->GetName() && input->GetCellData()->GetArray(array->GetName()) == array)
    {
      throw std::invalid_argument(std::string("array '") + array->GetName() +
        "' is cell data; the RAF samples point data: apply Cell Data to Point Data first");
    }
    throw std::invalid_argument(std::string("array '") +
      (array->GetName() ? array->GetName() : "") + "' is not a point array of the input");
  }
  if (array->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    std::ostringstream msg;
    msg << "array '" << array->GetName() << "' has " << array->GetNumberOfTuples()
        << " tuples for " << input->GetNumberOfPoints() << " points";
    throw std::invalid_argument(msg.str());
  }
  input->GetExtent(block.grid.extent);
  // Ghost layers (vtkGhostType) belong to the neighbours: the piece stands for its own points,
  // and so does its range (ghosts beyond the whole extent, a simulation's boundary values, are
  // no point of the volume; the others are a neighbour's, counted there).
  raf::Extent own;
  const bool ghosts = nonGhostExtent(input, own);
  const int* e = block.grid.extent;
  const bool part = ghosts && own != raf::Extent{ { e[0], e[1], e[2], e[3], e[4], e[5] } };
  extractScalar(array, this->Component, field, !part);
  block.type = field.type;
  block.values = field.values;
  block.finiteMin = field.finiteMin;
  block.finiteMax = field.finiteMax;
  if (ghosts)
  {
    block.piece = own;
    if (own[0] > own[1])
    {
      block.empty = true; // nothing but ghosts
      return;
    }
    if (part)
    {
      const std::int64_t nx = e[1] - e[0] + 1, ny = e[3] - e[2] + 1;
      const std::size_t B = static_cast<std::size_t>(raf::scalarSize(block.type));
      const auto* base = static_cast<const unsigned char*>(block.values);
      block.finiteMin = std::numeric_limits<double>::infinity();
      block.finiteMax = -block.finiteMin;
      for (int k = own[4]; k <= own[5]; ++k)
      {
        for (int j = own[2]; j <= own[3]; ++j)
        {
          const std::int64_t row = (own[0] - e[0]) + nx * ((j - e[2]) + ny * static_cast<std::int64_t>(k - e[4]));
          raf::widenFiniteRange(block.type, base + static_cast<std::size_t>(row) * B,
            own[1] - own[0] + 1, block.finiteMin, block.finiteMax);
        }
      }
    }
  }
}

void vtkRayAttenuationFunction::CollectPieces(vtkDataObject* input, vtkInformation* inInfo,
  std::vector<vtkSmartPointer<vtkImageData>>& pieces, int whole[6])
{
  const MPI_Comm comm = mpiComm(this->Controller);
  if (this->LayoutAgreed)
  {
    // The adaptor agreed the layout over the processes before the step: this process's image
    // piece as it is, the pipeline's whole extent, and no collective here (a problem is this
    // process's, agreed by the computation's first round).
    std::fill(this->LastSamplingDimensions, this->LastSamplingDimensions + 3, 0);
    auto* image = vtkImageData::SafeDownCast(input);
    if (!image)
    {
      throw std::invalid_argument(std::string("LayoutAgreed is set, but the input is a ") +
        input->GetClassName() + ", not image data");
    }
    if (!inInfo || !inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
    {
      throw std::invalid_argument("LayoutAgreed is set, but the input announces no whole extent");
    }
    inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
    pieces.emplace_back(image);
    return;
  }
  // What this process holds. Nothing may throw before the collective steps below, so a
  // problem is kept and raised after them.
  std::string problem;
  int resample = 0;
  double points = 0.0;
  if (auto* image = vtkImageData::SafeDownCast(input))
  {
    pieces.emplace_back(image);
  }
  else if (vtkUniformGridAMR::SafeDownCast(input))
  {
    resample = 1; // levels of different spacings: one image only after resampling
  }
  else if (auto* composite = vtkCompositeDataSet::SafeDownCast(input))
  {
    vtkSmartPointer<vtkCompositeDataIterator> it;
    it.TakeReference(composite->NewIterator());
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
    {
      vtkDataObject* leaf = it->GetCurrentDataObject();
      if (auto* image = vtkImageData::SafeDownCast(leaf))
      {
        pieces.emplace_back(image);
      }
      else if (auto* ds = vtkDataSet::SafeDownCast(leaf))
      {
        resample = ds->GetNumberOfPoints() > 0 ? 1 : resample;
      }
    }
  }
  else if (vtkDataSet::SafeDownCast(input))
  {
    resample = 1;
  }
  else
  {
    problem = std::string("the input is a ") + input->GetClassName() +
      ": the RAF needs image data or a dataset it can resample to image data";
  }
  if (auto* ds = vtkDataSet::SafeDownCast(input))
  {
    points = static_cast<double>(ds->GetNumberOfPoints());
  }
  else if (auto* composite = vtkCompositeDataSet::SafeDownCast(input))
  {
    points = static_cast<double>(composite->GetNumberOfPoints());
  }
  if (comm != MPI_COMM_NULL)
  {
    int any = resample;
    MPI_Allreduce(&resample, &any, 1, MPI_INT, MPI_MAX, comm);
    resample = any;
  }

  if (resample)
  {
    // Every process resamples its part; vtkPResampleToImage decomposes the image collectively
    // and hands each process a piece (any layout: the core sorts out who owns what).
    pieces.clear();
    double bounds[6] = { 1, -1, 1, -1, 1, -1 };
    if (auto* ds = vtkDataSet::SafeDownCast(input))
    {
      if (ds->GetNumberOfPoints() > 0)
      {
        ds->GetBounds(bounds);
      }
    }
    else if (auto* composite = vtkCompositeDataSet::SafeDownCast(input))
    {
      if (composite->GetNumberOfPoints() > 0)
      {
        composite->GetBounds(bounds);
      }
    }
    double lo[4] = { bounds[0], bounds[2], bounds[4], 0.0 }, hi[4] = { bounds[1], bounds[3], bounds[5], 0.0 };
    if (!(bounds[0] <= bounds[1]))
    {
      for (int a = 0; a < 3; ++a)
      {
        lo[a] = std::numeric_limits<double>::infinity();
        hi[a] = -std::numeric_limits<double>::infinity();
      }
    }
    hi[3] = points;
    if (comm != MPI_COMM_NULL)
    {
      double glo[4], ghi[4];
      MPI_Allreduce(lo, glo, 3, MPI_DOUBLE, MPI_MIN, comm);
      MPI_Allreduce(hi, ghi, 4, MPI_DOUBLE, MPI_MAX, comm);
      double total = 0.0;
      MPI_Allreduce(&points, &total, 1, MPI_DOUBLE, MPI_SUM, comm);
      std::copy(glo, glo + 3, lo);
      std::copy(ghi, ghi + 3, hi);
      points = total;
    }
    const double global[6] = { lo[0], hi[0], lo[1], hi[1], lo[2], hi[2] };
    int dims[3];
    automaticDimensions(global, points, this->SamplingDimensions, dims);
    int cloud = vtkPolyData::SafeDownCast(input) ? 1 : 0;
    if (comm != MPI_COMM_NULL)
    {
      MPI_Allreduce(MPI_IN_PLACE, &cloud, 1, MPI_INT, MPI_MAX, comm);
    }
    const int rank = this->Controller ? this->Controller->GetLocalProcessId() : 0;
    const int size = this->Controller ? this->Controller->GetNumberOfProcesses() : 1;
    if (cloud)
    {
      // Polydata are points to probe nothing with: interpolated with a kernel instead.
      auto* ds = vtkDataSet::SafeDownCast(input);
      vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
      const std::string name = arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME())
        ? arrayInfo->Get(vtkDataObject::FIELD_NAME())
        : "";
      vtkDataArray* values = ds && ds->GetNumberOfPoints() > 0 ? chosenPointArray(ds, name) : nullptr;
      if (ds && ds->GetNumberOfPoints() > 0 && !values && problem.empty())
      {
        problem = name.empty() ? std::string("the point cloud has no point scalars")
                               : "the point cloud has no point array named '" + name + "'";
      }
      int comps = values ? values->GetNumberOfComponents() : 0;
      if (comm != MPI_COMM_NULL)
      {
        MPI_Allreduce(MPI_IN_PLACE, &comps, 1, MPI_INT, MPI_MAX, comm);
      }
      if (values && values->GetNumberOfComponents() != comps && problem.empty())
      {
        problem = "the processes' point arrays have different numbers of components";
      }
      const double maxPoints = 512.0 * 512.0 * 512.0;
      if (static_cast<double>(dims[0]) * dims[1] * dims[2] > maxPoints)
      {
        throw std::invalid_argument("Sampling Dimensions of a point cloud are limited to " +
          std::to_string(static_cast<long long>(maxPoints)) + " points");
      }
      double spacing[3];
      for (int a = 0; a < 3; ++a)
      {
        spacing[a] = dims[a] > 1 ? (global[2 * a + 1] - global[2 * a]) / (dims[a] - 1) : 1.0;
      }
      const std::string arrayName =
        values && values->GetName() ? values->GetName() : (name.empty() ? "values" : name);
      pieces.push_back(interpolatePointCloud(ds, problem.empty() ? values : nullptr,
        std::max(1, comps), arrayName.c_str(), comm, dims, lo, spacing, rank, size));
      whole[0] = 0;
      whole[1] = dims[0] - 1;
      whole[2] = 0;
      whole[3] = dims[1] - 1;
      whole[4] = 0;
      whole[5] = dims[2] - 1;
      std::copy(dims, dims + 3, this->LastSamplingDimensions);
      if (!problem.empty())
      {
        throw std::invalid_argument(problem);
      }
      return;
    }
    vtkNew<vtkPResampleToImage> resampler;
    resampler->SetController(this->Controller);
    resampler->SetUseInputBounds(true);
    resampler->SetSamplingDimensions(dims);
    vtkSmartPointer<vtkDataObject> copy;
    copy.TakeReference(input->NewInstance());
    copy->ShallowCopy(input);
    resampler->SetInputDataObject(copy);
    resampler->UpdatePiece(rank, size, 0);
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->ShallowCopy(resampler->GetOutput());
    pieces.push_back(image);
    resampler->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
    this->LastSamplingDimensions[0] = dims[0];
    this->LastSamplingDimensions[1] = dims[1];
    this->LastSamplingDimensions[2] = dims[2];
  }
  else
  {
    std::fill(this->LastSamplingDimensions, this->LastSamplingDimensions + 3, 0);
    // The whole extent: what the pipeline announces for image data, else the extent of all
    // the pieces of all processes. A process whose pipeline announces none (a rank with no
    // data, whose empty image announces its own empty extent) takes what the others announce:
    // it must still render their volume with them. Announced extents that differ stay as
    // they are (the computation refuses them: whole-extent disagreement).
    // lo/hi: the pieces' [0..2] and the announced whole extents' [3..5].
    int lo[6], hi[6];
    std::fill(lo, lo + 6, std::numeric_limits<int>::max());
    std::fill(hi, hi + 6, std::numeric_limits<int>::min());
    bool announces = false;
    for (const auto& p : pieces)
    {
      if (p->GetNumberOfPoints() > 0)
      {
        const int* e = p->GetExtent();
        for (int a = 0; a < 3; ++a)
        {
          lo[a] = std::min(lo[a], e[2 * a]);
          hi[a] = std::max(hi[a], e[2 * a + 1]);
        }
      }
    }
    if (vtkImageData::SafeDownCast(input) && inInfo &&
      inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
    {
      int announced[6];
      inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), announced);
      announces = announced[0] <= announced[1] && announced[2] <= announced[3] &&
        announced[4] <= announced[5];
      if (announces)
      {
        for (int a = 0; a < 3; ++a)
        {
          lo[3 + a] = announced[2 * a];
          hi[3 + a] = announced[2 * a + 1];
        }
      }
    }
    if (comm != MPI_COMM_NULL)
    {
      MPI_Allreduce(MPI_IN_PLACE, lo, 6, MPI_INT, MPI_MIN, comm);
      MPI_Allreduce(MPI_IN_PLACE, hi, 6, MPI_INT, MPI_MAX, comm);
    }
    if (announces)
    {
      inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
    }
    else
    {
      const int from = lo[3] <= hi[3] ? 3 : 0; // announced by another process, or the pieces'
      for (int a = 0; a < 3; ++a)
      {
        whole[2 * a] = lo[from + a];
        whole[2 * a + 1] = hi[from + a];
      }
    }
  }
  if (!problem.empty())
  {
    throw std::invalid_argument(problem);
  }
}

void vtkRayAttenuationFunction::DescribeRequest(raf::RafRequest& r)
{
  r.dvr = this->OutputMode == DVR;
  r.bins = this->NumberOfBins;
  r.customRange = this->UseCustomRange;
  r.range[0] = this->ScalarRange[0];
  r.range[1] = this->ScalarRange[1];
  r.width = this->ImageSize[0];
  r.height = this->ImageSize[1];
  r.explicitCamera = this->CameraMode == EXPLICIT;
  r.camera.position = raf::Vec3(this->Position);
  r.camera.focalPoint = raf::Vec3(this->FocalPoint);
  r.camera.viewUp = raf::Vec3(this->ViewUp);
  r.camera.viewAngle = this->ViewAngle;
  r.camera.parallelProjection = this->ParallelProjection;
  r.camera.parallelScale = this->ParallelScale;
  r.azimuth = this->Azimuth;
  r.elevation = this->Elevation;
  r.zoom = this->Zoom;
  r.parallelProjection = this->ParallelProjection;
  r.viewAngle = this->ViewAngle;
  r.sampleDistance = this->SampleDistance;
  r.unitDistance = this->OpacityUnitDistance;
  if (this->OpacityFunction)
  {
    bool resampled = false;
    r.opacity = toCore(this->OpacityFunction, resampled).points();
    if (resampled)
    {
      vtkWarningMacro(<< "opacity function nodes with midpoint != 0.5 or sharpness != 0 were "
                         "resampled into a piecewise-linear function");
    }
  }
  r.binOpacityScale = this->BinOpacityScales;
  r.depthMoment = this->ComputeDepthMoment;
  r.opticalDepth = this->ComputeOpticalDepth || this->ComputeOpticalDepthMoments;
  r.opticalDepthMoments = this->ComputeOpticalDepthMoments;
  r.depthLayers = this->DepthLayers;
  if (r.dvr && this->ColorFunction)
  {
    colorPoints(this->ColorFunction, r.colorX, r.colorRGB);
  }
  r.perBinColors = this->PerBinColors;
  r.strategy = static_cast<raf::CompositeStrategy>(this->CompositeStrategy);
  r.exchange = static_cast<raf::BoundaryExchangeMode>(this->BoundaryExchange);
  r.synchronousSends = this->SynchronousSends;
  r.maximumOutputBytes = this->MaximumOutputBytes;
  r.maximumSamplesPerRay = this->MaximumSamplesPerRay;
}

void vtkRayAttenuationFunction::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "OutputMode: " << (this->OutputMode == DVR ? "DVR" : "RAF") << "\n";
  os << indent << "NumberOfBins: " << this->NumberOfBins << "\n";
  os << indent << "Component: " << this->Component << "\n";
  os << indent << "UseCustomRange: " << this->UseCustomRange << "\n";
  os << indent << "ScalarRange: " << this->ScalarRange[0] << " " << this->ScalarRange[1] << "\n";
  os << indent << "ImageSize: " << this->ImageSize[0] << " x " << this->ImageSize[1] << "\n";
  os << indent << "CameraMode: " << (this->CameraMode == EXPLICIT ? "EXPLICIT" : "DEFAULT_VIEW")
     << "\n";
  os << indent << "Position: " << this->Position[0] << " " << this->Position[1] << " "
     << this->Position[2] << "\n";
  os << indent << "FocalPoint: " << this->FocalPoint[0] << " " << this->FocalPoint[1] << " "
     << this->FocalPoint[2] << "\n";
  os << indent << "ViewUp: " << this->ViewUp[0] << " " << this->ViewUp[1] << " " << this->ViewUp[2]
     << "\n";
  os << indent << "ViewAngle: " << this->ViewAngle << "\n";
  os << indent << "ParallelProjection: " << this->ParallelProjection << "\n";
  os << indent << "ParallelScale: " << this->ParallelScale << "\n";
  os << indent << "Azimuth: " << this->Azimuth << " Elevation: " << this->Elevation
     << " Zoom: " << this->Zoom << "\n";
  os << indent << "SampleDistance: " << this->SampleDistance << "\n";
  os << indent << "OpacityUnitDistance: " << this->OpacityUnitDistance << "\n";
  os << indent << "ComputeDepthMoment: " << this->ComputeDepthMoment << "\n";
  os << indent << "PerBinColors: " << this->PerBinColors << "\n";
  os << indent << "ComputeOpticalDepth: " << this->ComputeOpticalDepth << "\n";
  os << indent << "ComputeOpticalDepthMoments: " << this->ComputeOpticalDepthMoments << "\n";
  os << indent << "DepthLayers: " << this->DepthLayers << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "MaximumOutputBytes: " << this->MaximumOutputBytes << "\n";
  os << indent << "MaximumSamplesPerRay: " << this->MaximumSamplesPerRay << "\n";
  os << indent << "CompositeStrategy: " << this->CompositeStrategy << "\n";
  os << indent << "BoundaryExchange: " << this->BoundaryExchange << "\n";
  os << indent << "SynchronousSends: " << this->SynchronousSends << "\n";
  os << indent << "PiecesAsGiven: " << this->PiecesAsGiven << "\n";
  os << indent << "LayoutAgreed: " << this->LayoutAgreed << "\n";
  os << indent << "SamplingDimensions: " << this->SamplingDimensions[0] << " "
     << this->SamplingDimensions[1] << " " << this->SamplingDimensions[2] << "\n";
  os << indent << "BinOpacityScales:";
  for (double f : this->BinOpacityScales)
  {
    os << " " << f;
  }
  os << "\n";
  os << indent << "OpacityFunction: " << this->OpacityFunction << "\n";
  os << indent << "ColorFunction: " << this->ColorFunction << "\n";
  os << indent << "Controller: " << this->Controller << "\n";
  os << indent << "LastSampleCount: " << this->LastSampleCount << "\n";
  os << indent << "LastTotalTime: " << this->LastTotalTime << "\n";
  os << indent << "LastSamplingTime: " << this->LastSamplingTime << "\n";
  os << indent << "LastNumberOfThreads: " << this->LastNumberOfThreads << "\n";
}
