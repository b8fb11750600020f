// The Catalyst path of the in-situ adaptor, a module that libraf_insitu loads (dlopen) only when
// the configuration asks for mode "catalyst", so that simulations using the native path never
// load Python or ParaView.
//
// Legacy Catalyst: a vtkCPProcessor on the adaptor's communicator, running the v2 script
// Python/catalyst/raf_pipeline.py through vtkCPPythonScriptV2Pipeline. Each triggered step
// hands the script a vtkImageData channel of this rank's block (zero-copy when the block has no
// ghost layers) with the whole extent; the script computes the RAF with the RayAttenuation
// filter, process 0 appends the entries, and the figures (phase times, bytes) come back
// through the data description's user data.
#include "vtkPython.h" // first: Python.h must precede the system headers

#include "rafInsituInternal.h"
#include "rafOutputFields.h"

#include "vtkAOSDataArrayTemplate.h"
#include "vtkCPDataDescription.h"
#include "vtkCPInputDataDescription.h"
#include "vtkCPProcessor.h"
#include "vtkCPPythonScriptV2Pipeline.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkMPI.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPythonInterpreter.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkType.h"

#include <algorithm>
#include <cstdlib>
#include <array>
#include <cstdio>
#include <cstring>
#include <limits>

namespace raf
{
namespace insitu
{
namespace
{
int vtkTypeOf(int t)
{
  switch (t)
  {
    case RAF_INSITU_INT8:
      return VTK_SIGNED_CHAR;
    case RAF_INSITU_UINT8:
      return VTK_UNSIGNED_CHAR;
    case RAF_INSITU_INT16:
      return VTK_SHORT;
    case RAF_INSITU_UINT16:
      return VTK_UNSIGNED_SHORT;
    case RAF_INSITU_INT32:
      return VTK_INT;
    case RAF_INSITU_UINT32:
      return VTK_UNSIGNED_INT;
    case RAF_INSITU_INT64:
      return VTK_LONG_LONG;
    case RAF_INSITU_UINT64:
      return VTK_UNSIGNED_LONG_LONG;
    case RAF_INSITU_FLOAT64:
      return VTK_DOUBLE;
    default:
      return VTK_FLOAT;
  }
}

std::string directoryOf(const std::string& p)
{
  const auto i = p.find_last_of('/');
  return i == std::string::npos ? std::string(".") : p.substr(0, i);
}

/// The channel: this rank's block as a vtkImageData holding the selected array (all its
/// components, as the simulation stores them; the filter picks the component).
vtkSmartPointer<vtkImageData> channelImage(const PreparedBlock& p)
{
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetOrigin(p.origin);
  img->SetSpacing(p.spacing);
  vtkSmartPointer<vtkDataArray> array;
  array.TakeReference(vtkDataArray::CreateDataArray(vtkTypeOf(p.type)));
  array->SetName(p.arrayName.c_str());
  array->SetNumberOfComponents(std::max(1, p.components));
  if (p.empty)
  {
    img->SetExtent(0, -1, 0, -1, 0, -1);
    array->SetNumberOfTuples(0);
    img->GetPointData()->AddArray(array);
    return img;
  }
  img->SetExtent(const_cast<int*>(p.extent.data()));
  const raf_insitu_array& a = p.block->arrays[p.arrayIndex];
  const vtkIdType points = img->GetNumberOfPoints();
  if (p.contiguous)
  {
    // Zero copy: VTK reads the simulation's memory (or the adaptor's x-fastest copy of a
    // z-fastest block, alive until the step ends) and never frees it (save = 1).
    array->SetVoidArray(const_cast<void*>(p.arrayData), points * a.components, 1);
  }
  else
  {
    // Ghost layers around the block: copy the block's own points, row by row.
    array->SetNumberOfTuples(points);
    const int* g = p.ghosts;
    const int* e = p.block->extent;
    const std::int64_t nx = e[1] - e[0] + 1, ny = e[3] - e[2] + 1, nz = e[5] - e[4] + 1;
    const std::int64_t mx = nx + g[0] + g[1], my = ny + g[2] + g[3];
    const std::size_t tuple = static_cast<std::size_t>(array->GetDataTypeSize()) * a.components;
    const auto* src = static_cast<const unsigned char*>(p.arrayData);
    auto* dst = static_cast<unsigned char*>(array->GetVoidPointer(0));
    for (std::int64_t k = 0; k < nz; ++k)
    {
      for (std::int64_t j = 0; j < ny; ++j)
      {
        const std::int64_t from = g[0] + mx * ((j + g[2]) + my * (k + g[4]));
        std::memcpy(dst, src + from * static_cast<std::int64_t>(tuple), tuple * nx);
        dst += tuple * nx;
      }
    }
  }
  img->GetPointData()->AddArray(array);
  img->GetPointData()->SetActiveScalars(p.arrayName.c_str());
  return img;
}

class CatalystBackend : public Backend
{
public:
  void initialize(const Context& context) override
  {
    this->Ctx = context;
    const Config& c = *context.config;
    this->Processor = vtkSmartPointer<vtkCPProcessor>::New();
    MPI_Comm comm = context.comm;
    vtkMPICommunicatorOpaqueComm opaque(&comm);
    if (!this->Processor->Initialize(opaque))
    {
      fail(RAF_INSITU_ERROR_CATALYST, "vtkCPProcessor::Initialize failed (Catalyst can be "
                                      "initialized once per process)");
    }
    // The configuration, validated here, goes to the script once, before it is imported (a
    // Python call, not the environment): the script takes it instead of reading its own.
    this->check(directoryOf(c.script));
    this->Pipeline = vtkSmartPointer<vtkCPPythonScriptV2Pipeline>::New();
    if (!this->Pipeline->Initialize(c.script.c_str()))
    {
      fail(RAF_INSITU_ERROR_CATALYST,
        "Catalyst could not prepare the pipeline script " + c.script + " (see its messages)");
    }
    this->Processor->AddPipeline(this->Pipeline);
    this->importScript(c.script);
  }

  Figures finalize(std::string&, int&) override
  {
    if (this->Processor)
    {
      this->Processor->Finalize();
    }
    this->Pipeline = nullptr;
    this->Processor = nullptr;
    return Figures();
  }

  Figures execute(std::int64_t step, double time, const PreparedBlock& p, std::string& localError,
    int& localCode) override
  {
    const Config& c = *this->Ctx.config;
    vtkNew<vtkCPDataDescription> dd;
    dd->AddInput(c.channel.c_str());
    dd->SetTimeData(time, static_cast<vtkIdType>(step));
    vtkCPInputDataDescription* idd = dd->GetInputDescriptionByName(c.channel.c_str());
    idd->SetWholeExtent(const_cast<int*>(p.whole.data()));
    vtkNew<vtkFieldData> user;
    dd->SetUserData(user);
    Figures f;
    if (!this->Processor->RequestDataDescription(dd))
    {
      return f; // the script's trigger says no
    }
    vtkSmartPointer<vtkImageData> image = channelImage(p);
    idd->SetGrid(image);
    const int ok = this->Processor->CoProcess(dd);
    vtkFieldData* back = dd->GetUserData();
    if (auto* err = back ? vtkStringArray::SafeDownCast(back->GetAbstractArray(PipelineFigures::ErrorName)) : nullptr)
    {
      if (err->GetNumberOfValues() > 0 && !err->GetValue(0).empty())
      {
        localError = err->GetValue(0);
        localCode = RAF_INSITU_ERROR_CATALYST;
      }
    }
    auto* fig = back ? vtkDoubleArray::SafeDownCast(back->GetArray(PipelineFigures::FieldName)) : nullptr;
    if (fig && fig->GetNumberOfValues() >= PipelineFigures::Count)
    {
      const PipelineFigures got = PipelineFigures::unpack(fig->GetPointer(0));
      f.exchange = got.exchange;
      f.sampling = got.sampling;
      f.compositing = got.compositing;
      f.gather = got.gather;
      f.write = got.write;
      f.bytes = got.bytes; // the entries themselves are counted by the delivery
    }
    else if (localError.empty())
    {
      localError = "the Catalyst pipeline did not run (see its messages above)";
      localCode = RAF_INSITU_ERROR_CATALYST;
    }
    if (!ok && localError.empty())
    {
      localError = "the Catalyst pipeline failed (see its messages above)";
      localCode = RAF_INSITU_ERROR_CATALYST;
    }
    // The delivery is collective: every rank takes part or none (the failing ranks' errors
    // are agreed after the step).
    int ready = localError.empty() ? 1 : 0, all = ready;
    if (this->Ctx.size > 1)
    {
      MPI_Allreduce(&ready, &all, 1, MPI_INT, MPI_MIN, this->Ctx.comm);
    }
    if (all)
    {
      this->deliverViews(step, time, p, back, f, localError, localCode);
    }
    return f;
  }

private:
  /// The images the script left in the user data (one per view: this rank's rows of the
  /// filter's output, as its compositing left them, and the output's field data, under
  /// "raf_view<V>_"), delivered as the native path delivers its own: rows gathered to rank 0,
  /// the entry written by rank 0's writer thread. Nothing travels through ParaView's gather.
  void deliverViews(std::int64_t step, double time, const PreparedBlock& p, vtkFieldData* back,
    Figures& f, std::string& localError, int& localCode)
  {
    const Config& c = *this->Ctx.config;
    bool writing = this->Ctx.rank == 0;
    for (std::size_t v = 0; v < c.views.size(); ++v)
    {
      const std::string prefix = "raf_view" + std::to_string(v) + "_";
      ViewImage image;
      for (int i = 0; i < back->GetNumberOfArrays(); ++i)
      {
        vtkDataArray* a = back->GetArray(i);
        const char* n = a ? a->GetName() : nullptr;
        if (!n || std::strncmp(n, prefix.c_str(), prefix.size()) != 0 ||
          std::strncmp(n + prefix.size(), "raf_", 4) != 0)
        {
          continue;
        }
        FieldArray field;
        field.name = n + prefix.size();
        field.components = a->GetNumberOfComponents();
        for (vtkIdType t = 0; t < a->GetNumberOfTuples(); ++t)
        {
          for (int k = 0; k < field.components; ++k)
          {
            field.values.push_back(a->GetComponent(t, k));
          }
        }
        image.fields.push_back(std::move(field));
      }
      auto value = [&](const char* name, std::size_t i) -> double
      {
        for (const FieldArray& a : image.fields)
        {
          if (a.name == name && a.values.size() > i)
          {
            return a.values[i];
          }
        }
        return 0.0;
      };
      image.width = static_cast<int>(value("raf_image_size", 0));
      image.height = static_cast<int>(value("raf_image_size", 1));
      image.bins = static_cast<int>(value("raf_bins", 0));
      image.rows[0] = static_cast<int>(value("raf_rows", 0));
      image.rows[1] = static_cast<int>(value("raf_rows", 1));
      if (image.width <= 0 || image.height <= 0 || image.bins <= 0)
      {
        localError = "the Catalyst pipeline left no image for view " + std::to_string(v);
        localCode = RAF_INSITU_ERROR_CATALYST;
        image.rows[0] = image.rows[1] = 0; // still take part in the gathers
      }
      // VTK rows run bottom to top: this rank's rows reversed are the store's order. Set 0 is
      // the RAF, set 1 + l depth layer l (layer_NN_<name>; every rank has depth_layers of them).
      const int n = std::max(0, image.rows[1] - image.rows[0]);
      const std::size_t sets = 1 + static_cast<std::size_t>(c.depthLayers > 1 ? c.depthLayers : 0);
      std::vector<std::array<std::vector<float>, 4>> channels(sets);
      const char* names[4] = { "attenuation", "transmittance", "depth_moment", "optical_depth" };
      const int comps[4] = { image.bins, 1, image.bins, image.bins };
      for (std::size_t set = 0; set < sets; ++set)
      {
        char tag[24] = ""; // room for any int, so the compiler can prove no truncation
        if (set > 0)
        {
          std::snprintf(tag, sizeof(tag), "layer_%02d_", static_cast<int>(set - 1));
        }
        for (int k = 0; k < 4; ++k)
        {
          auto* a = vtkFloatArray::SafeDownCast(back->GetArray((prefix + tag + names[k]).c_str()));
          const std::size_t row = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(comps[k]);
          std::vector<float>& to = channels[set][static_cast<std::size_t>(k)];
          if (!a || n == 0 || a->GetNumberOfValues() < static_cast<vtkIdType>(row * static_cast<std::size_t>(n)))
          {
            const bool needed = set > 0 && n > 0 &&
              (k < 2 || (k == 2 && c.depthMoment) || (k == 3 && c.opticalDepth));
            if (needed)
            {
              // still take part in the gathers (collective), with the error agreed after
              to.assign(row * static_cast<std::size_t>(n), 0.0f);
              if (localError.empty())
              {
                localError = "the Catalyst pipeline left no " + std::string(tag) + names[k] +
                  " for view " + std::to_string(v);
                localCode = RAF_INSITU_ERROR_CATALYST;
              }
            }
            continue;
          }
          to.resize(row * static_cast<std::size_t>(n));
          const float* src = a->GetPointer(0);
          for (int j = 0; j < n; ++j)
          {
            std::memcpy(to.data() + row * static_cast<std::size_t>(j),
              src + row * static_cast<std::size_t>(n - 1 - j), row * sizeof(float));
          }
        }
      }
      auto channelsOf = [&](std::array<std::vector<float>, 4>& set)
      {
        ViewImage::Channels ch;
        ch.attenuation = set[0].data();
        ch.transmittance = set[1].data();
        ch.depthMoment = c.depthMoment ? set[2].data() : nullptr;
        ch.opticalDepth = c.opticalDepth ? set[3].data() : nullptr;
        return ch;
      };
      const ViewImage::Channels whole = channelsOf(channels[0]);
      image.attenuation = whole.attenuation;
      image.transmittance = whole.transmittance;
      image.depthMoment = whole.depthMoment;
      image.opticalDepth = whole.opticalDepth;
      for (std::size_t set = 1; set < sets; ++set)
      {
        image.layers.push_back(channelsOf(channels[set]));
      }
      this->Ctx.delivery->deliver(step, time, static_cast<int>(v), p, image, "catalyst",
        value("raf_timings", 0), f, writing, localError, localCode);
    }
  }

  /// Imports the script now, at initialize, rather than at the first triggered step (ParaView's
  /// Python modules, the plugin, the filter on the channel: most of a second): Catalyst's v2
  /// pipeline imports its script at its first CoProcess, so one is made here, for step -1,
  /// before any simulation step; the script's own RequestDataDescription declines that step,
  /// so nothing executes and nothing is written. Its channel holds an empty image; the first
  /// real step replaces it.
  void importScript(const std::string& script)
  {
    const Config& c = *this->Ctx.config;
    vtkNew<vtkCPDataDescription> dd;
    dd->AddInput(c.channel.c_str());
    dd->SetTimeData(-std::numeric_limits<double>::max(), -1);
    vtkCPInputDataDescription* idd = dd->GetInputDescriptionByName(c.channel.c_str());
    int none[6] = { 0, -1, 0, -1, 0, -1 };
    idd->SetWholeExtent(none);
    vtkNew<vtkImageData> empty;
    idd->SetGrid(empty);
    this->Processor->CoProcess(dd); // 0: the step was declined (or the import failed)
    // Catalyst reports a failed import only by printing it: the module is then not in
    // sys.modules (the v2 loader names it after the file).
    std::string name = script.substr(script.find_last_of('/') == std::string::npos ? 0 : script.find_last_of('/') + 1);
    if (name.size() > 3 && name.compare(name.size() - 3, 3, ".py") == 0)
    {
      name.resize(name.size() - 3);
    }
    vtkPythonScopeGilEnsurer gil;
    PyObject* modules = PyImport_GetModuleDict(); // borrowed
    if (!modules || !PyDict_GetItemString(modules, name.c_str()))
    {
      fail(RAF_INSITU_ERROR_CATALYST,
        "Catalyst could not import the pipeline script " + script + " (see its messages above)");
    }
  }

  /// Hands the effective configuration to the script's support module (adopted there once:
  /// the script then uses it) and finds now what the script would find wrong at its first
  /// step: the configuration, the raf package, the plugin.
  void check(const std::string& scriptDir)
  {
    vtkPythonInterpreter::Initialize();
    vtkPythonScopeGilEnsurer gil;
    PyObject* globals = PyDict_New();
    PyDict_SetItemString(globals, "__builtins__", PyEval_GetBuiltins());
    const std::string dir = Json(scriptDir).dump(); // a valid Python string literal
    const Config& c = *this->Ctx.config;
    const std::string text = Json(c.doc.dump()).dump();
    const std::string where = Json(c.where).dump();
    const std::string code = "import sys\n"
                             "_d = " + dir + "\n"
                             "if _d not in sys.path:\n"
                             "    sys.path.insert(0, _d)\n"
                             "error = ''\n"
                             "try:\n"
                             "    import raf_catalyst_support as _s\n"
                             "    _s.check(_d, " + text + ", " + where + ")\n"
                             "except BaseException as e:\n"
                             "    error = '%s' % (e,) if type(e).__name__ == 'RafError' else "
                             "'%s: %s' % (type(e).__name__, e)\n";
    PyObject* result = PyRun_String(code.c_str(), Py_file_input, globals, globals);
    std::string error;
    if (!result)
    {
      PyErr_Clear();
      error = "the Python check of the Catalyst script failed to run";
    }
    else
    {
      Py_DECREF(result);
      PyObject* e = PyDict_GetItemString(globals, "error");
      if (e && PyUnicode_Check(e))
      {
        error = PyUnicode_AsUTF8(e);
      }
    }
    Py_DECREF(globals);
    if (!error.empty())
    {
      fail(RAF_INSITU_ERROR_CONFIG, "Catalyst script " + this->Ctx.config->script + ": " + error);
    }
  }

  Context Ctx;
  vtkSmartPointer<vtkCPProcessor> Processor;
  vtkSmartPointer<vtkCPPythonScriptV2Pipeline> Pipeline;
};
}
}
}

extern "C" __attribute__((visibility("default"))) raf::insitu::Backend*
raf_insitu_new_catalyst_backend()
{
  return new raf::insitu::CatalystBackend();
}
