#include "vtkRAFRecolor.h"

#include "vtkRAFOutputFields.h"

#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkScalarsToColors.h"
#include "vtkUnsignedCharArray.h"

#include "rafReconstruction.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

vtkStandardNewMacro(vtkRAFRecolor);
vtkCxxSetObjectMacro(vtkRAFRecolor, LookupTable, vtkScalarsToColors);
vtkCxxSetObjectMacro(vtkRAFRecolor, OpacityFunction, vtkPiecewiseFunction);

namespace
{
/// Float32 values of point array `name` with `components` components, or null when absent.
const float* floats(vtkImageData* image, const char* name, int components, bool required)
{
  vtkDataArray* a = image->GetPointData()->GetArray(name);
  if (!a)
  {
    if (required)
    {
      throw std::invalid_argument(std::string("the input has no point array '") + name +
        "': it must be a RAF image (the RayAttenuation filter's output or a RAF store)");
    }
    return nullptr;
  }
  auto* f = vtkFloatArray::SafeDownCast(a);
  if (!f || f->GetNumberOfComponents() != components)
  {
    std::ostringstream msg;
    msg << "point array '" << name << "' must be float32 with " << components
        << " component(s), got " << a->GetDataTypeAsString() << " with "
        << a->GetNumberOfComponents();
    throw std::invalid_argument(msg.str());
  }
  return f->GetPointer(0);
}

/// Colour of a colour map at v, continuously for colour transfer functions (ParaView's colour
/// maps answer from a 256-step table when discretized).
std::vector<std::array<double, 3>> binColors(
  vtkScalarsToColors* lut, int bins, const double range[2])
{
  std::vector<std::array<double, 3>> c(static_cast<std::size_t>(bins));
  const double step = (range[1] - range[0]) / bins;
  vtkNew<vtkColorTransferFunction> plain;
  vtkScalarsToColors* eval = lut;
  if (auto* ctf = vtkColorTransferFunction::SafeDownCast(lut))
  {
    plain->DeepCopy(ctf);
    eval = plain;
  }
  for (int k = 0; k < bins; ++k)
  {
    const double v = range[0] + (k + 0.5) * step;
    if (!eval)
    {
      const double g = bins > 1 ? static_cast<double>(k) / (bins - 1) : 1.0;
      c[k] = { g, g, g };
      continue;
    }
    double rgb[3];
    eval->GetColor(v, rgb);
    c[k] = { rgb[0], rgb[1], rgb[2] };
  }
  return c;
}

std::vector<std::array<double, 2>> opacityPoints(vtkPiecewiseFunction* f)
{
  std::vector<std::array<double, 2>> pts;
  double node[4];
  for (int i = 0; i < f->GetSize(); ++i)
  {
    f->GetNodeValue(i, node);
    pts.push_back({ node[0], node[1] });
  }
  return pts;
}
}

vtkRAFRecolor::vtkRAFRecolor() = default;

vtkRAFRecolor::~vtkRAFRecolor()
{
  this->SetLookupTable(nullptr);
  this->SetOpacityFunction(nullptr);
}

vtkMTimeType vtkRAFRecolor::GetMTime()
{
  vtkMTimeType t = this->Superclass::GetMTime();
  if (this->LookupTable)
  {
    t = std::max(t, this->LookupTable->GetMTime());
  }
  if (this->OpacityFunction && this->OpacityModulation == NEW_OPACITY)
  {
    t = std::max(t, this->OpacityFunction->GetMTime());
  }
  return t;
}

void vtkRAFRecolor::AddBinOpacityScale(double factor)
{
  this->BinOpacityScales.push_back(factor);
  this->Modified();
}

void vtkRAFRecolor::ClearBinOpacityScales()
{
  if (!this->BinOpacityScales.empty())
  {
    this->BinOpacityScales.clear();
    this->Modified();
  }
}

int vtkRAFRecolor::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkRAFRecolor::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector);
  try
  {
    this->Execute(input, output);
    return 1;
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< e.what());
    output->Initialize();
    return 0;
  }
}

void vtkRAFRecolor::Execute(vtkImageData* input, vtkImageData* output)
{
  if (!input)
  {
    throw std::invalid_argument("the input is not a vtkImageData");
  }
  output->CopyStructure(input);
  output->GetFieldData()->PassData(input->GetFieldData());
  const vtkIdType P = input->GetNumberOfPoints();
  if (P == 0)
  {
    return; // this process holds no rows of the image
  }
  vtkDataArray* att = input->GetPointData()->GetArray("attenuation");
  if (!att)
  {
    floats(input, "attenuation", 1, true); // throws the message
  }
  const int N = att->GetNumberOfComponents();
  const float* F = floats(input, "attenuation", N, true);
  const float* T = floats(input, "transmittance", 1, true);
  const float* D = floats(input, "depth_moment", N, false);
  const float* Tau = floats(input, "optical_depth", N, false);
  const raf::OutputFields fields = vtkRAFOutputFields::Read(input->GetFieldData());
  if (!vtkRAFOutputFields::HasRange(input->GetFieldData()) || !(fields.range[0] < fields.range[1]))
  {
    throw std::invalid_argument("the input has no valid field data 'raf_range' (the bin range)");
  }
  const double range[2] = { fields.range[0], fields.range[1] };
  for (double b : this->Background)
  {
    if (!(b >= 0.0 && b <= 1.0))
    {
      throw std::invalid_argument("Background must be three numbers in [0, 1]");
    }
  }

  // --- opacity factors
  std::vector<double> s;
  if (this->OpacityModulation == BIN_FACTORS)
  {
    s = this->BinOpacityScales;
    if (s.size() == 1)
    {
      s.assign(static_cast<std::size_t>(N), s[0]);
    }
    if (static_cast<int>(s.size()) != N)
    {
      std::ostringstream msg;
      msg << "the RAF has " << N << " bins but " << s.size()
          << " opacity factors were given (give 1 or " << N << ")";
      throw std::invalid_argument(msg.str());
    }
    for (double f : s)
    {
      if (!(f >= 0.0) || !std::isfinite(f))
      {
        throw std::invalid_argument("opacity factors must be finite numbers >= 0");
      }
    }
  }
  else if (this->OpacityModulation == NEW_OPACITY)
  {
    if (!this->OpacityFunction || this->OpacityFunction->GetSize() < 1)
    {
      throw std::invalid_argument("OpacityModulation is 'new opacity function' but no "
                                  "OpacityFunction with points is set");
    }
    const std::vector<std::array<double, 2>>& old = fields.opacity;
    if (old.empty())
    {
      throw std::invalid_argument("the input has no field data 'raf_opacity' (the opacity the "
                                  "RAF was computed with), so a new opacity function cannot be "
                                  "turned into factors; give per-bin factors instead");
    }
    s = raf::opacityScaleFromOpacity(old, opacityPoints(this->OpacityFunction), N, range);
  }
  const bool modulated =
    !s.empty() && std::any_of(s.begin(), s.end(), [](double f) { return f != 1.0; });
  // Depth layers (the filter's DepthLayers): layer_LL_attenuation, ..., front first.
  struct Layer
  {
    const float *F, *T, *D, *Tau, *M1, *M2;
  };
  std::vector<Layer> layers;
  for (int l = 0;; ++l)
  {
    char prefix[16];
    std::snprintf(prefix, sizeof(prefix), "layer_%02d_", l);
    const std::string p = prefix;
    if (!input->GetPointData()->GetArray((p + "attenuation").c_str()))
    {
      break;
    }
    layers.push_back({ floats(input, (p + "attenuation").c_str(), N, true),
      floats(input, (p + "transmittance").c_str(), 1, true),
      floats(input, (p + "depth_moment").c_str(), N, false),
      floats(input, (p + "optical_depth").c_str(), N, false),
      floats(input, (p + "optical_depth_moment1").c_str(), N, false),
      floats(input, (p + "optical_depth_moment2").c_str(), N, false) });
  }
  auto requested = static_cast<raf::ModulationMethod>(this->Method);
  if (requested == raf::ModulationMethod::Auto && layers.size() > 1)
  {
    requested = raf::ModulationMethod::Layered; // as raf.reconstruct's auto
  }
  const bool layered = requested == raf::ModulationMethod::Layered;
  if (layered && layers.empty())
  {
    throw std::invalid_argument("opacity modulation method 'layered' needs the depth layers, "
                                "which the RAF does not hold (generate it with Depth Layers > 1, "
                                "or raf_generate.py --depth-layers L)");
  }
  bool layersD = !layers.empty(), layersTau = !layers.empty(), layersMoments = !layers.empty();
  for (const Layer& l : layers)
  {
    layersD = layersD && l.D;
    layersTau = layersTau && l.Tau;
    layersMoments = layersMoments && l.M1 && l.M2;
  }
  // With Tau and both moments in every layer each interval gets the spread model (as
  // raf.modulation.uses_spread decides for the whole entry); else none does.
  const bool spread = layersTau && layersMoments;
  // Layered: each layer with the best single-interval method its channels allow.
  const raf::ModulationMethod method = layered
    ? raf::resolveMethod(raf::ModulationMethod::Auto, layersD, layersTau)
    : raf::resolveMethod(requested, D != nullptr, Tau != nullptr);

  // --- the image
  const std::vector<std::array<double, 3>> C = binColors(this->LookupTable, N, range);
  vtkNew<vtkFloatArray> rgb;
  rgb->SetName("reconstruction");
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(P);
  vtkNew<vtkUnsignedCharArray> colors;
  colors->SetName("colors");
  colors->SetNumberOfComponents(3);
  colors->SetNumberOfTuples(P);
  vtkNew<vtkFloatArray> trans;
  trans->SetName("transmittance");
  trans->SetNumberOfTuples(P);
  float* out = rgb->GetPointer(0);
  unsigned char* out8 = colors->GetPointer(0);
  float* outT = trans->GetPointer(0);
  const double* B = this->Background;

  vtkSMPThreadLocal<raf::ModulationScratch> scratch;
  vtkSMPThreadLocal<std::vector<double>> modulatedF;
  vtkSMPThreadLocal<std::vector<double>> layerF;
  vtkSMPThreadLocal<std::vector<raf::RafPixel>> layerPixels;
  vtkSMPTools::Config config;
  if (!std::getenv("VTK_SMP_BACKEND_IN_USE"))
  {
    config.Backend = "STDThread";
  }
  vtkSMPTools::LocalScope(config,
    [&]()
    {
      vtkSMPTools::For(0, P,
        [&](vtkIdType begin, vtkIdType end)
        {
          std::vector<double>& Fp = modulatedF.Local();
          Fp.resize(static_cast<std::size_t>(N));
          raf::ModulationScratch& w = scratch.Local();
          std::vector<double>& Fl = layerF.Local();
          Fl.resize(static_cast<std::size_t>(N));
          std::vector<raf::RafPixel>& lp = layerPixels.Local();
          lp.resize(layers.size());
          for (vtkIdType i = begin; i < end; ++i)
          {
            const std::size_t o = static_cast<std::size_t>(i) * N;
            double Tp = T[i];
            if (modulated && layered)
            {
              for (std::size_t l = 0; l < layers.size(); ++l)
              {
                lp[l].F = layers[l].F + o;
                lp[l].T = layers[l].T[i];
                lp[l].D = layers[l].D ? layers[l].D + o : nullptr;
                lp[l].Tau = layers[l].Tau ? layers[l].Tau + o : nullptr;
                lp[l].M1 = spread ? layers[l].M1 + o : nullptr;
                lp[l].M2 = spread ? layers[l].M2 + o : nullptr;
              }
              Tp = raf::modulateLayers(lp.data(), static_cast<int>(lp.size()), N, s.data(),
                method, Fp.data(), Fl.data(), w);
            }
            else if (modulated)
            {
              raf::RafPixel px;
              px.F = F + o;
              px.T = T[i];
              px.D = D ? D + o : nullptr;
              px.Tau = Tau ? Tau + o : nullptr;
              Tp = raf::modulate(px, N, s.data(), method, Fp.data(), w);
            }
            else
            {
              for (int k = 0; k < N; ++k)
              {
                Fp[k] = F[o + k];
              }
            }
            for (int c = 0; c < 3; ++c)
            {
              double v = Tp * B[c];
              for (int k = 0; k < N; ++k)
              {
                v += Fp[k] * C[k][c];
              }
              out[3 * i + c] = static_cast<float>(v);
              // conventions item 11: round(clamp(c, 0, 1) * 255)
              out8[3 * i + c] =
                static_cast<unsigned char>(std::lround(std::min(1.0, std::max(0.0, v)) * 255.0));
            }
            outT[i] = static_cast<float>(Tp);
          }
        });
    });
  vtkPointData* pd = output->GetPointData();
  pd->AddArray(rgb);
  pd->AddArray(trans);
  pd->SetScalars(colors);
}

void vtkRAFRecolor::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LookupTable: " << this->LookupTable << "\n";
  os << indent << "OpacityModulation: " << this->OpacityModulation << "\n";
  os << indent << "BinOpacityScales:";
  for (double f : this->BinOpacityScales)
  {
    os << " " << f;
  }
  os << "\n";
  os << indent << "OpacityFunction: " << this->OpacityFunction << "\n";
  os << indent << "Method: " << this->Method << "\n";
  os << indent << "Background: " << this->Background[0] << " " << this->Background[1] << " "
     << this->Background[2] << "\n";
}
