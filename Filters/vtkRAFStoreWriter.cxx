#include "vtkRAFStoreWriter.h"

#include "vtkRAFOutputFields.h"

#include "vtkAlgorithmOutput.h"
#include "vtkDataArray.h"
#include "vtkDemandDrivenPipeline.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkRAFImageMerge.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"

#include "rafOptions.h"
#include "rafStoreLayout.h"
#include "rafStoreReader.h"
#include "rafStoreWriter.h"

#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <string>
#include <stdexcept>
#include <vector>

vtkStandardNewMacro(vtkRAFStoreWriter);
vtkCxxSetObjectMacro(vtkRAFStoreWriter, Controller, vtkMultiProcessController);

namespace
{
const char* const EncodingNames[] = { "float32", "png16", "png8", "gmm", "gmm-fixed", "kde",
  "png16-log", "png-light", "png-depth" };

/// The index in EncodingNames of the options table's default encoding.
int defaultEncoding()
{
  for (int i = 0; i < static_cast<int>(std::size(EncodingNames)); ++i)
  {
    if (std::string(EncodingNames[i]) == raf::options::DefaultEncoding)
    {
      return i;
    }
  }
  return 0;
}

/// Point array `name` of `image` with its rows flipped into the store's order (row 0 on top);
/// empty when absent. Throws when it has the wrong number of components.
std::vector<float> storeRows(vtkImageData* image, const char* name, int components, bool required)
{
  vtkDataArray* a = image->GetPointData()->GetArray(name);
  if (!a)
  {
    if (required)
    {
      throw std::invalid_argument(std::string("the input has no point array '") + name +
        "' (write the RAF output of the RayAttenuation filter, not its DVR output)");
    }
    return {};
  }
  if (a->GetNumberOfComponents() != components)
  {
    throw std::invalid_argument(std::string("point array '") + name + "' has " +
      std::to_string(a->GetNumberOfComponents()) + " components, expected " +
      std::to_string(components));
  }
  const int* dims = image->GetDimensions();
  const int W = dims[0], H = dims[1];
  std::vector<float> out(static_cast<std::size_t>(W) * H * components);
  for (int j = 0; j < H; ++j)
  {
    const std::size_t row = static_cast<std::size_t>(H - 1 - j); // VTK row j, store row H-1-j
    for (int i = 0; i < W; ++i)
    {
      const vtkIdType id = static_cast<vtkIdType>(j) * W + i;
      for (int c = 0; c < components; ++c)
      {
        out[(row * W + i) * components + c] = static_cast<float>(a->GetComponent(id, c));
      }
    }
  }
  return out;
}

/// The depth layers of the image (the filter's DepthLayers > 1, or a layered entry read by
/// vtkRAFStoreReader): point arrays layer_NN_attenuation, ... front first, and the boundaries
/// raf_layer_boundaries; none when the image has no layer_00_attenuation.
void readLayers(vtkImageData* image, vtkFieldData* fd, raf::EntryData& e)
{
  for (int l = 0;; ++l)
  {
    char tag[16];
    std::snprintf(tag, sizeof(tag), "layer_%02d_", l);
    const std::string p = tag;
    if (!image->GetPointData()->GetArray((p + "attenuation").c_str()))
    {
      break;
    }
    raf::EntryArrays a;
    a.width = e.arrays.width;
    a.height = e.arrays.height;
    a.bins = e.arrays.bins;
    a.attenuation = storeRows(image, (p + "attenuation").c_str(), a.bins, true);
    a.transmittance = storeRows(image, (p + "transmittance").c_str(), 1, true);
    // a layer has the entry's channels (docs/format.md), whatever else the image holds
    if (!e.arrays.depthMoment.empty())
    {
      a.depthMoment = storeRows(image, (p + "depth_moment").c_str(), a.bins, true);
    }
    if (!e.arrays.opticalDepth.empty())
    {
      a.opticalDepth = storeRows(image, (p + "optical_depth").c_str(), a.bins, true);
    }
    if (!e.arrays.opticalDepthMoment1.empty())
    {
      a.opticalDepthMoment1 = storeRows(image, (p + "optical_depth_moment1").c_str(), a.bins, true);
      a.opticalDepthMoment2 = storeRows(image, (p + "optical_depth_moment2").c_str(), a.bins, true);
    }
    e.layers.push_back(std::move(a));
  }
  if (e.layers.empty())
  {
    return;
  }
  e.layerBoundaries = vtkRAFOutputFields::Read(fd).layerBoundaries;
  if (e.layerBoundaries.size() != e.layers.size() + 1)
  {
    throw std::invalid_argument("the input has " + std::to_string(e.layers.size()) +
      " depth layers (layer_NN_attenuation) but " +
      (e.layerBoundaries.empty() ? std::string("no field data 'raf_layer_boundaries'")
                                 : std::to_string(e.layerBoundaries.size()) +
            " values of 'raf_layer_boundaries'") +
      "; " + std::to_string(e.layers.size() + 1) + " are needed");
  }
}

/// The entry's metadata from the image's field data (and from raf_meta when present): the one
/// "filter result -> store entry" step, raf::entryMetaOf, as the in-situ adaptor takes it.
raf::EntryMeta entryMeta(vtkFieldData* fd, const char* arrayName)
{
  raf::EntryMeta m;
  const std::string stored = vtkRAFOutputFields::String(fd, "raf_meta");
  if (!stored.empty())
  {
    try
    {
      m = raf::describeEntryMeta(raf::Json::parse(stored));
      m.generator.reset(); // this writer writes the entry
    }
    catch (const std::exception&)
    {
      m = raf::EntryMeta();
    }
  }
  if (!vtkRAFOutputFields::HasRange(fd))
  {
    throw std::invalid_argument("the input has no field data 'raf_range' (the bin range); write "
                                "the output of the RayAttenuation filter or of vtkRAFStoreReader");
  }
  m = raf::entryMetaOf(vtkRAFOutputFields::Read(fd), m);
  if (arrayName && *arrayName)
  {
    m.array = arrayName;
  }
  return m;
}
}

vtkRAFStoreWriter::vtkRAFStoreWriter()
  : Encoding(defaultEncoding())
  , Time(std::numeric_limits<double>::quiet_NaN())
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(0);
  this->SetController(vtkMultiProcessController::GetGlobalController());
}

vtkRAFStoreWriter::~vtkRAFStoreWriter()
{
  this->SetFileName(nullptr);
  this->SetEncodingParameters(nullptr);
  this->SetArrayName(nullptr);
  this->SetController(nullptr);
}

void vtkRAFStoreWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "Encoding: " << EncodingNames[this->Encoding] << "\n";
  os << indent << "EncodingParameters: "
     << (this->EncodingParameters ? this->EncodingParameters : "(none)") << "\n";
  os << indent << "TimeStep: " << this->TimeStep << "\n";
  os << indent << "View: " << this->View << "\n";
  os << indent << "Time: " << this->Time << "\n";
  os << indent << "Append: " << this->Append << "\n";
  os << indent << "Overwrite: " << this->Overwrite << "\n";
}

int vtkRAFStoreWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

vtkTypeBool vtkRAFStoreWriter::ProcessRequest(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA()))
  {
    return this->RequestData(request, inputVector, outputVector);
  }
  return this->Superclass::ProcessRequest(request, inputVector, outputVector);
}

int vtkRAFStoreWriter::Write()
{
  if (this->GetNumberOfInputConnections(0) < 1)
  {
    vtkErrorMacro(<< "no input to write");
    return 0;
  }
  // Each process asks for its own piece, as ParaView's representations do: the RayAttenuation
  // filter then renders and composites its share, and the rows are gathered below. (Asking for
  // the whole extent on every process, as writers of plain data sets do, would hand every
  // process the whole volume.)
  vtkMultiProcessController* c = this->Controller;
  vtkAlgorithmOutput* connection = this->GetInputConnection(0, 0);
  vtkAlgorithm* producer = connection->GetProducer();
  const int port = connection->GetIndex();
  vtkNew<vtkInformationVector> requests;
  for (int p = 0; p <= port; ++p)
  {
    vtkNew<vtkInformation> r;
    if (p == port)
    {
      r->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(),
        c ? c->GetLocalProcessId() : 0);
      r->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(),
        c ? c->GetNumberOfProcesses() : 1);
      r->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
    }
    requests->Append(r);
  }
  producer->Update(port, requests);
  return this->WriteImage(
    vtkImageData::SafeDownCast(producer->GetOutputDataObject(port)), this->GetInputInformation(0, 0));
}

int vtkRAFStoreWriter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  return this->WriteImage(vtkImageData::GetData(inInfo), inInfo);
}

int vtkRAFStoreWriter::WriteImage(vtkImageData* input, vtkInformation* inInfo)
{
  vtkMultiProcessController* c = this->Controller;
  const int procs = c ? c->GetNumberOfProcesses() : 1;
  const int rank = c ? c->GetLocalProcessId() : 0;
  this->LastEntryDirectory.clear();

  // Every process's rows to process 0, joined there.
  vtkSmartPointer<vtkImageData> image = input;
  if (procs > 1)
  {
    std::vector<vtkSmartPointer<vtkDataObject>> pieces;
    auto mine = vtkSmartPointer<vtkImageData>::New();
    if (input)
    {
      mine->ShallowCopy(input);
    }
    c->Gather(mine, pieces, 0);
    if (rank == 0)
    {
      auto merge = vtkSmartPointer<vtkRAFImageMerge>::New();
      for (const auto& p : pieces)
      {
        merge->AddInputData(p);
      }
      merge->Update();
      image = merge->GetOutput();
    }
  }

  int ok = 1;
  std::string error;
  if (rank == 0)
  {
    try
    {
      if (!this->FileName || !*this->FileName)
      {
        throw std::invalid_argument("no FileName: set it to the store directory to write");
      }
      if (!image || image->GetNumberOfPoints() == 0)
      {
        throw std::invalid_argument("the input image is empty");
      }
      vtkFieldData* fd = image->GetFieldData();
      const std::string order = vtkRAFOutputFields::String(fd, "raf_row_order");
      if (!order.empty() && order != "bottom_to_top")
      {
        throw std::invalid_argument("unexpected raf_row_order '" + order + "'");
      }
      const int* dims = image->GetDimensions();
      raf::EntryData e;
      vtkDataArray* att = image->GetPointData()->GetArray("attenuation");
      e.arrays.width = dims[0];
      e.arrays.height = dims[1];
      e.arrays.bins = att ? att->GetNumberOfComponents() : 0;
      e.arrays.attenuation = storeRows(image, "attenuation", e.arrays.bins, true);
      e.arrays.transmittance = storeRows(image, "transmittance", 1, true);
      e.arrays.depthMoment = storeRows(image, "depth_moment", e.arrays.bins, false);
      e.arrays.opticalDepth = storeRows(image, "optical_depth", e.arrays.bins, false);
      e.arrays.opticalDepthMoment1 = storeRows(image, "optical_depth_moment1", e.arrays.bins, false);
      e.arrays.opticalDepthMoment2 = storeRows(image, "optical_depth_moment2", e.arrays.bins, false);
      e.meta = entryMeta(fd, this->ArrayName);
      readLayers(image, fd, e);

      // Time step and time: given, or from the pipeline's time.
      const bool hasTime = input && input->GetInformation()->Has(vtkDataObject::DATA_TIME_STEP());
      const double dataTime =
        hasTime ? input->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()) : 0.0;
      int step = this->TimeStep;
      if (step < 0)
      {
        step = 0;
        if (hasTime && inInfo->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS()))
        {
          const int n = inInfo->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
          const double* times = inInfo->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
          for (int i = 0; i < n; ++i)
          {
            if (times[i] <= dataTime)
            {
              step = i;
            }
          }
        }
      }
      e.timeStep = step;
      e.view = this->View;
      e.time = std::isnan(this->Time) ? (hasTime ? dataTime : static_cast<double>(step)) : this->Time;

      raf::Encoding encoding{ EncodingNames[this->Encoding], raf::Json() };
      if (this->EncodingParameters && *this->EncodingParameters)
      {
        try
        {
          encoding.params = raf::Json::parse(this->EncodingParameters);
        }
        catch (const std::exception& ex)
        {
          throw std::invalid_argument(
            std::string("EncodingParameters is not a JSON object: ") + ex.what());
        }
      }
      if (this->Append)
      {
        this->LastEntryDirectory = raf::appendEntry(this->FileName, e, encoding);
      }
      else
      {
        raf::writeStore(this->FileName, { e }, encoding, this->Overwrite);
        this->LastEntryDirectory =
          std::string(this->FileName) + "/" + raf::layout::entryDirName(e.timeStep, e.view);
      }
    }
    catch (const std::exception& ex)
    {
      error = ex.what();
      ok = 0;
    }
  }
  if (procs > 1)
  {
    c->Broadcast(&ok, 1, 0); // every process fails or succeeds together
  }
  if (!ok)
  {
    vtkErrorMacro(<< (rank == 0 ? error : std::string("process 0 could not write the store")));
  }
  return ok;
}
