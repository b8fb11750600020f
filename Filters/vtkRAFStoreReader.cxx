#include "vtkRAFStoreReader.h"
#include "vtkRAFOutputPresentation.h"

#include "vtkRAFOutputFields.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"

#include "rafJson.h"
#include "rafStoreReader.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkRAFStoreReader);

/// The open store, kept between requests; reopened when the file name changes.
struct vtkRAFStoreReader::vtkInternals
{
  std::string OpenedName;
  std::unique_ptr<raf::StoreReader> Store;

  /// Opens `name` unless it is open already; throws raf::StoreError.
  const raf::StoreReader& Open(const char* name)
  {
    if (!name || !*name)
    {
      throw raf::StoreError("no FileName: set it to a raf.json or meta.json");
    }
    if (!this->Store || this->OpenedName != name)
    {
      this->Store.reset();
      this->Store = std::make_unique<raf::StoreReader>(name);
      this->OpenedName = name;
    }
    return *this->Store;
  }

  /// The entries of `view` (-1: the lowest view), sorted by time step.
  std::vector<const raf::StoreEntry*> EntriesOf(int view) const
  {
    const auto views = this->Store->views();
    const int v = view >= 0 ? view : (views.empty() ? 0 : views.front());
    std::vector<const raf::StoreEntry*> out;
    for (const auto& e : this->Store->entries())
    {
      if (e.view() == v)
      {
        out.push_back(&e);
      }
    }
    if (out.empty())
    {
      std::string held;
      for (int w : views)
      {
        held += (held.empty() ? "" : ", ") + std::to_string(w);
      }
      throw raf::StoreError(this->Store->path() + ": no entry of view " + std::to_string(v) +
        "; the store holds views " + held);
    }
    return out;
  }
};

namespace
{
void addField(vtkFieldData* fd, const char* name, std::initializer_list<double> values)
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  for (double v : values)
  {
    a->InsertNextValue(v);
  }
  fd->AddArray(a);
}

void addString(vtkFieldData* fd, const char* name, const std::string& value)
{
  auto a = vtkSmartPointer<vtkStringArray>::New();
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}
}

vtkRAFStoreReader::vtkRAFStoreReader()
  : Internals(new vtkInternals)
{
  this->SetNumberOfInputPorts(0);
}

vtkRAFStoreReader::~vtkRAFStoreReader()
{
  this->SetFileName(nullptr);
  delete this->Internals;
}

void vtkRAFStoreReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "TimeStep: " << this->TimeStep << "\n";
  os << indent << "View: " << this->View << "\n";
  os << indent << "ReadGroundTruth: " << this->ReadGroundTruth << "\n";
}

int vtkRAFStoreReader::CanReadFile(const char* name)
{
  if (!name)
  {
    return 0;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(name);
  if (fs::is_directory(p, ec))
  {
    p = fs::is_regular_file(p / "raf.json", ec) ? p / "raf.json" : p / "meta.json";
  }
  const std::string file = p.filename().string();
  if (file != "raf.json" && file != "meta.json")
  {
    return 0;
  }
  try
  {
    const raf::Json doc = raf::readJsonObject(p.string());
    const auto format = doc.find("format");
    return format != doc.end() && format->is_string() &&
        format->get<std::string>() == (file == "raf.json" ? "raf-store" : "raf-entry")
      ? 1
      : 0;
  }
  catch (const std::exception&)
  {
    return 0;
  }
}

int vtkRAFStoreReader::GetNumberOfTimeSteps()
{
  try
  {
    return static_cast<int>(this->Internals->Open(this->FileName).timeSteps().size());
  }
  catch (const std::exception&)
  {
    return 0;
  }
}

int vtkRAFStoreReader::GetTimeStepValue(int i)
{
  try
  {
    const auto steps = this->Internals->Open(this->FileName).timeSteps();
    return i >= 0 && i < static_cast<int>(steps.size()) ? steps[static_cast<std::size_t>(i)] : -1;
  }
  catch (const std::exception&)
  {
    return -1;
  }
}

int vtkRAFStoreReader::GetNumberOfViews()
{
  try
  {
    return static_cast<int>(this->Internals->Open(this->FileName).views().size());
  }
  catch (const std::exception&)
  {
    return 0;
  }
}

int vtkRAFStoreReader::GetViewValue(int i)
{
  try
  {
    const auto views = this->Internals->Open(this->FileName).views();
    return i >= 0 && i < static_cast<int>(views.size()) ? views[static_cast<std::size_t>(i)] : -1;
  }
  catch (const std::exception&)
  {
    return -1;
  }
}

int vtkRAFStoreReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* out = outputVector->GetInformationObject(0);
  try
  {
    this->Internals->Open(this->FileName);
    const auto entries = this->Internals->EntriesOf(this->View);
    const raf::StoreEntry* first = entries.front();
    if (this->TimeStep >= 0)
    {
      first = &this->Internals->Store->entry(this->TimeStep, entries.front()->view());
    }
    const int extent[6] = { 0, first->width() - 1, 0, first->height() - 1, 0, 0 };
    out->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
    out->Set(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT(), 1);
    out->Remove(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    out->Remove(vtkStreamingDemandDrivenPipeline::TIME_RANGE());
    if (this->TimeStep < 0)
    {
      std::vector<double> times;
      for (const auto* e : entries)
      {
        times.push_back(e->time());
      }
      std::sort(times.begin(), times.end());
      times.erase(std::unique(times.begin(), times.end()), times.end());
      out->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), times.data(),
        static_cast<int>(times.size()));
      const double range[2] = { times.front(), times.back() };
      out->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
    }
    vtkDataObject::SetPointDataActiveScalarInfo(out, VTK_FLOAT, first->bins());
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< e.what());
    return 0;
  }
  return 1;
}

int vtkRAFStoreReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkImageData* output = vtkImageData::GetData(outInfo);
  try
  {
    const raf::StoreReader& store = this->Internals->Open(this->FileName);
    const auto entries = this->Internals->EntriesOf(this->View);
    const raf::StoreEntry* entry = entries.front();
    if (this->TimeStep >= 0)
    {
      entry = &store.entry(this->TimeStep, entries.front()->view());
    }
    else if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
    {
      // The entry with the largest time not after the requested one (the first before all).
      const double t = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
      for (const auto* e : entries)
      {
        if (e->time() <= t && e->time() >= entry->time())
        {
          entry = e;
        }
      }
    }
    const int W = entry->width(), H = entry->height();
    // The rows asked for (a piece of the image under MPI), clamped to the image.
    int ext[6] = { 0, W - 1, 0, H - 1, 0, 0 };
    if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT()))
    {
      int u[6];
      outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), u);
      ext[0] = std::max(0, u[0]);
      ext[1] = std::min(W - 1, u[1]);
      ext[2] = std::max(0, u[2]);
      ext[3] = std::min(H - 1, u[3]);
    }
    output->Initialize();
    output->SetOrigin(0.0, 0.0, 0.0);
    output->SetSpacing(1.0, 1.0, 1.0);
    output->SetExtent(ext);
    const int nx = ext[1] - ext[0] + 1, ny = ext[3] - ext[2] + 1;
    vtkPointData* pd = output->GetPointData();
    if (nx > 0 && ny > 0)
    {
      std::vector<std::string> names = { "attenuation", "transmittance", "depth_moment",
        "optical_depth", "optical_depth_moment1", "optical_depth_moment2" };
      if (this->ReadGroundTruth)
      {
        names.emplace_back("ground_truth_rgb");
        names.emplace_back("ground_truth_transmittance");
      }
      // The rows asked for of a decoded (H, W, comps) array, as point array `arrayName`.
      auto addRows = [&](const std::string& arrayName, const std::vector<float>& values, int comps)
      {
        auto a = vtkSmartPointer<vtkFloatArray>::New();
        a->SetName(arrayName.c_str());
        a->SetNumberOfComponents(comps);
        a->SetNumberOfTuples(static_cast<vtkIdType>(nx) * ny);
        float* dst = a->GetPointer(0);
        // VTK row j is the store's row H - 1 - j (conventions item 7).
        for (int j = ext[2]; j <= ext[3]; ++j)
        {
          const std::size_t from =
            (static_cast<std::size_t>(H - 1 - j) * W + static_cast<std::size_t>(ext[0])) * comps;
          std::copy(values.begin() + static_cast<long>(from),
            values.begin() + static_cast<long>(from + static_cast<std::size_t>(nx) * comps),
            dst + static_cast<std::size_t>(j - ext[2]) * nx * comps);
        }
        pd->AddArray(a);
      };
      auto componentsOf = [&](const std::string& name)
      {
        const auto shape = entry->arrayShape(name);
        return shape.size() > 2 ? static_cast<int>(shape[2]) : 1;
      };
      for (const auto& name : names)
      {
        if (entry->hasArray(name))
        {
          addRows(name, entry->readArray(name), componentsOf(name));
        }
      }
      // Depth layers as the RayAttenuation filter outputs them (layer_NN_<array>), so that
      // RAF Recolor's 'layered' method and the store writer take them.
      for (int l = 0; entry->hasLayers() && l < entry->depthLayers(); ++l)
      {
        char tag[16];
        std::snprintf(tag, sizeof(tag), "layer_%02d_", l);
        for (const char* name : { "attenuation", "transmittance", "depth_moment", "optical_depth",
               "optical_depth_moment1", "optical_depth_moment2" })
        {
          if (entry->hasArray(name))
          {
            addRows(tag + std::string(name), entry->readLayerArray(l, name), componentsOf(name));
          }
        }
      }
      pd->SetActiveScalars("attenuation");
    }
    vtkFieldData* fd = output->GetFieldData();
    const raf::EntryMeta meta = entry->describe();
    raf::OutputFields fields;
    fields.bins = entry->bins();
    fields.range = { { entry->range()[0], entry->range()[1] } };
    fields.imageSize = std::array<int, 2>{ { W, H } };
    fields.rows = std::array<int, 2>{ { H - 1 - ext[3], H - ext[2] } };
    fields.camera = meta.camera;
    if (meta.sampleDistance && meta.unitDistance)
    {
      fields.sampling = raf::OutputFields::Sampling{ *meta.sampleDistance, *meta.unitDistance };
    }
    fields.opacity = meta.opacity;
    fields.layerBoundaries = entry->layerBoundaries();
    if (entry->hasArray("optical_depth_moment1"))
    {
      fields.momentOrigin = entry->momentOrigin();
    }
    vtkRAFOutputFields::Write(fd, fields);
    // The entry's identity and its stored metadata, which only a store gives.
    addField(fd, "raf_time_step", { static_cast<double>(entry->timeStep()) });
    addField(fd, "raf_view", { static_cast<double>(entry->view()) });
    addField(fd, "raf_time", { entry->time() });
    addString(fd, "raf_encoding", entry->encoding());
    addString(fd, "raf_meta", entry->meta().dump(2));
    vtkRAFHideHelperArrays(fd);
    if (meta.camera)
    {
      // Where the filter that wrote the entry placed it (vtkRAFOutputPresentation.h).
      const raf::StoreCamera& c = *meta.camera;
      const double camera[12] = { c.position[0], c.position[1], c.position[2], c.focalPoint[0],
        c.focalPoint[1], c.focalPoint[2], c.viewUp[0], c.viewUp[1], c.viewUp[2], c.viewAngle,
        c.parallelProjection ? 1.0 : 0.0, c.parallelScale };
      double origin[3], spacing[3];
      vtkRAFPlaceImage(camera, W, H, origin, spacing);
      output->SetOrigin(origin);
      output->SetSpacing(spacing);
    }
    output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), entry->time());
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    vtkErrorMacro(<< e.what());
    return 0;
  }
  return 1;
}
