// The Catalyst path of the in-situ adaptor, a module that libraf_insitu loads (dlopen) only when
// the configuration asks for mode "catalyst", so that simulations using the native path never
// load Python or ParaView.
//
// Legacy Catalyst: a vtkCPProcessor on the adaptor's communicator, running the v2 script
// Python/catalyst/raf_pipeline.py through vtkCPPythonScriptV2Pipeline. Each triggered step
// hands the script a vtkImageData channel of this rank's block with the whole extent (zero copy
// when the block has no ghost layers, or when its ghosts are current: then the memory box with
// its ghost cells marked in vtkGhostType, so that the filter exchanges nothing); the script updates the RayAttenuation filter once per
// view and hands each view's output to this module through a sink it was given at initialize
// (a shallow copy is kept: no pixel copied); after CoProcess the rows go to rank 0 by the
// adaptor's own gather, and rank 0's writer thread appends the entries (rafInsituDelivery.h).
// An error of the script comes back in the data description's user data (raf_error).
#include "vtkPython.h" // first: Python.h must precede the system headers

#include "rafInsituInternal.h"
#include "rafOutputFields.h"

#include "vtkAOSDataArrayTemplate.h"
#include "vtkAlgorithm.h"
#include "vtkCPDataDescription.h"
#include "vtkCellData.h"
#include "vtkDataSetAttributes.h"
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
#include "vtkPythonUtil.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkType.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <cstdlib>
#include <array>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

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

/// vtkGhostType of the cells of memory box `box` (a cell at its lower corner): DUPLICATECELL
/// for every cell outside `own`'s cells, the points the block stands for with its current
/// ghosts (its extent and the shared layer beyond each upper face with a neighbour). The
/// filter's owner box is then `own`, as the native path's (rafInsituNative.cxx): the blocks
/// share boundary points, and nothing is exchanged.
vtkSmartPointer<vtkUnsignedCharArray> ghostCells(const Extent& box, const Extent& own)
{
  auto ghosts = vtkSmartPointer<vtkUnsignedCharArray>::New();
  ghosts->SetName(vtkDataSetAttributes::GhostArrayName());
  std::int64_t cells[3];
  for (int a = 0; a < 3; ++a)
  {
    cells[a] = std::max<std::int64_t>(1, box[2 * a + 1] - box[2 * a]);
  }
  ghosts->SetNumberOfTuples(cells[0] * cells[1] * cells[2]);
  unsigned char* g = ghosts->GetPointer(0);
  auto inside = [&](int a, std::int64_t i)
  {
    const std::int64_t c = box[2 * a] + i; // the cell's lower corner
    return c >= own[2 * a] && c < own[2 * a + 1];
  };
  for (std::int64_t k = 0; k < cells[2]; ++k)
  {
    const bool kz = inside(2, k);
    for (std::int64_t j = 0; j < cells[1]; ++j)
    {
      const bool jy = kz && inside(1, j);
      for (std::int64_t i = 0; i < cells[0]; ++i)
      {
        *g++ = jy && inside(0, i) ? 0 : vtkDataSetAttributes::DUPLICATECELL;
      }
    }
  }
  return ghosts;
}

/// The channel: this rank's block as a vtkImageData holding the selected array (all its
/// components, as the simulation stores them; the filter picks the component). With current
/// ghosts (`p.readGhosts`) the simulation's memory box itself, ghost cells marked
/// (`ghosts`, kept by the caller while the box stays the same), zero copy.
vtkSmartPointer<vtkImageData> channelImage(const PreparedBlock& p, vtkUnsignedCharArray* ghosts)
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
  const raf_insitu_array& a = p.block->arrays[p.arrayIndex];
  if (p.readGhosts)
  {
    Extent box = memoryBox(p);
    img->SetExtent(box.data());
    array->SetVoidArray(const_cast<void*>(p.arrayData), img->GetNumberOfPoints() * a.components, 1);
    img->GetPointData()->AddArray(array);
    img->GetPointData()->SetActiveScalars(p.arrayName.c_str());
    img->GetCellData()->AddArray(ghosts);
    return img;
  }
  img->SetExtent(const_cast<int*>(p.extent.data()));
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

class CatalystBackend;

/// raf_catalyst_support's adaptor sink, `take_view(view, algorithm)`: the script calls it after
/// each view's update; the backend keeps a shallow copy of the filter's output (this rank's
/// rows as compositing left them, no pixel copied) for the delivery after CoProcess.
PyObject* takeView(PyObject* self, PyObject* args);

PyMethodDef TakeViewMethod = { "raf_insitu_take_view", takeView, METH_VARARGS,
  "take_view(view, algorithm): hand the filter's output for this view to the C adaptor" };

constexpr const char* CapsuleName = "raf_insitu_catalyst_backend";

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
    this->setSink(true);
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
      this->setSink(false);
    }
    this->Pipeline = nullptr;
    this->Processor = nullptr;
    this->Taken.clear();
    return Figures();
  }

  Figures execute(std::int64_t step, double time, const PreparedBlock& p, std::string& localError,
    int& localCode) override
  {
    const Config& c = *this->Ctx.config;
    vtkNew<vtkCPDataDescription> dd;
    dd->AddInput(c.channel.c_str());
    dd->SetTimeData(time, static_cast<vtkIdType>(step));
    // The adaptor has triggered this step (by the configuration the script's own trigger is
    // made of): no RequestDataDescription round trip into Python, which vtkCPProcessor would
    // otherwise make twice per step (once asked, once more inside CoProcess).
    dd->SetForceOutput(true);
    vtkCPInputDataDescription* idd = dd->GetInputDescriptionByName(c.channel.c_str());
    idd->SetWholeExtent(const_cast<int*>(p.whole.data()));
    vtkNew<vtkFieldData> user;
    dd->SetUserData(user);
    if (p.readGhosts)
    {
      const Extent box = memoryBox(p), own = extentWithUpperGhosts(p);
      if (!this->Ghosts || box != this->GhostsBox || own != this->GhostsOwn)
      {
        this->Ghosts = ghostCells(box, own);
        this->GhostsBox = box;
        this->GhostsOwn = own;
      }
    }
    idd->SetGrid(channelImage(p, this->Ghosts));
    this->Taken.clear();
    const Clock::time_point t0 = Clock::now();
    const int ok = this->Processor->CoProcess(dd);
    const double coprocess = since(t0);
    Figures f;
    vtkFieldData* back = dd->GetUserData();
    if (auto* err = back ? vtkStringArray::SafeDownCast(back->GetAbstractArray(PipelineFigures::ErrorName)) : nullptr)
    {
      if (err->GetNumberOfValues() > 0 && !err->GetValue(0).empty())
      {
        localError = err->GetValue(0);
        localCode = RAF_INSITU_ERROR_CATALYST;
      }
    }
    if (localError.empty() && this->Taken.size() != c.views.size())
    {
      localError = "the Catalyst script " + c.script + " handed " +
        std::to_string(this->Taken.size()) + " of " + std::to_string(c.views.size()) +
        " view(s) to the adaptor (raf_catalyst_support's sink); is it this version's "
        "raf_pipeline.py? (see its messages above)";
      localCode = RAF_INSITU_ERROR_CATALYST;
    }
    if (!ok && localError.empty())
    {
      localError = "the Catalyst pipeline failed (see its messages above)";
      localCode = RAF_INSITU_ERROR_CATALYST;
    }
    // The filter's own phase times (raf_timings: total, sampling, exchange, compositing); the
    // rest of CoProcess, the Python and ParaView around the filter, is counted with the gather.
    double filter = 0.0;
    for (const auto& image : this->Taken)
    {
      auto* t = image ? vtkDoubleArray::SafeDownCast(image->GetFieldData()->GetArray("raf_timings")) : nullptr;
      if (t && t->GetNumberOfValues() >= 4)
      {
        filter += t->GetValue(0);
        f.sampling += t->GetValue(1);
        f.exchange += t->GetValue(2);
        f.compositing += t->GetValue(3);
      }
    }
    f.gather = std::max(0.0, coprocess - filter);
    // The delivery is collective: every rank takes part, a failed one with no rows, which rank
    // 0 learns in the delivery's own gather of the row spans (then nothing is written; the
    // errors are agreed after the step): no round of agreement of its own here.
    this->deliverViews(step, time, p, f, localError, localCode);
    this->Taken.clear(); // the images' arrays go with them
    return f;
  }

  /// The sink: keeps view `view`'s output of `algorithm` (a shallow copy: the filter's next
  /// execution makes new arrays, these stay as they are).
  void take(int view, vtkAlgorithm* algorithm)
  {
    auto* out = vtkImageData::SafeDownCast(algorithm->GetOutputDataObject(0));
    if (view < 0 || static_cast<std::size_t>(view) >= this->Ctx.config->views.size() || !out)
    {
      throw std::invalid_argument("take_view: view " + std::to_string(view) + " of " +
        std::to_string(this->Ctx.config->views.size()) + ", or an output that is not image data");
    }
    if (this->Taken.size() <= static_cast<std::size_t>(view))
    {
      this->Taken.resize(static_cast<std::size_t>(view) + 1);
    }
    auto copy = vtkSmartPointer<vtkImageData>::New();
    copy->ShallowCopy(out);
    this->Taken[static_cast<std::size_t>(view)] = copy;
  }

private:
  /// Each view's image the script handed over (take): this rank's rows of the filter's
  /// output, as its compositing left them (VTK's order, bottom to top), and the output's field
  /// data, delivered as the native path delivers its own: rows gathered to rank 0 straight
  /// from the filter's arrays (reversed to the store's order by the gather itself), the entry
  /// written by rank 0's writer thread. Nothing travels through ParaView's gather, and no
  /// pixel is copied before the gather.
  void deliverViews(std::int64_t step, double time, const PreparedBlock& p, Figures& f,
    std::string& localError, int& localCode)
  {
    const Config& c = *this->Ctx.config;
    bool writing = this->Ctx.rank == 0;
    for (std::size_t v = 0; v < c.views.size(); ++v)
    {
      vtkImageData* taken = v < this->Taken.size() ? this->Taken[v].Get() : nullptr;
      vtkFieldData* fd = taken ? taken->GetFieldData() : nullptr;
      vtkPointData* pd = taken ? taken->GetPointData() : nullptr;
      ViewImage image;
      image.bottomUp = true;
      for (int i = 0; fd && i < fd->GetNumberOfArrays(); ++i)
      {
        vtkDataArray* a = fd->GetArray(i);
        const char* n = a ? a->GetName() : nullptr;
        if (!n || std::strncmp(n, "raf_", 4) != 0)
        {
          continue;
        }
        FieldArray field;
        field.name = n;
        field.components = a->GetNumberOfComponents();
        field.values.reserve(static_cast<std::size_t>(a->GetNumberOfValues()));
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
      // The configuration's size on every rank (the gathers' counts must agree); an image of
      // another size is this rank's error.
      image.width = c.width;
      image.height = c.height;
      image.bins = c.bins;
      image.rows[0] = static_cast<int>(value("raf_rows", 0));
      image.rows[1] = static_cast<int>(value("raf_rows", 1));
      if (static_cast<int>(value("raf_image_size", 0)) != c.width ||
        static_cast<int>(value("raf_image_size", 1)) != c.height ||
        static_cast<int>(value("raf_bins", 0)) != c.bins || image.rows[0] < 0 ||
        image.rows[1] > c.height)
      {
        if (localError.empty())
        {
          localError = "the Catalyst pipeline left no image of the configuration's size for view " +
            std::to_string(v);
          localCode = RAF_INSITU_ERROR_CATALYST;
        }
        image.rows[0] = image.rows[1] = 0; // still take part in the gathers
      }
      // Set 0 is the RAF, set 1 + l depth layer l (layer_NN_<name>; every rank has
      // depth_layers of them).
      const int n = std::max(0, image.rows[1] - image.rows[0]);
      const std::size_t sets = 1 + static_cast<std::size_t>(c.depthLayers > 1 ? c.depthLayers : 0);
      std::vector<std::array<const float*, 6>> channels(
        sets, { { nullptr, nullptr, nullptr, nullptr, nullptr, nullptr } });
      std::vector<std::vector<float>> standIns; // zeros for a missing channel (see below)
      const char* names[6] = { "attenuation", "transmittance", "depth_moment", "optical_depth",
        "optical_depth_moment1", "optical_depth_moment2" };
      const int comps[6] = { image.bins, 1, image.bins, image.bins, image.bins, image.bins };
      for (std::size_t set = 0; set < sets; ++set)
      {
        char tag[24] = ""; // room for any int, so the compiler can prove no truncation
        if (set > 0)
        {
          std::snprintf(tag, sizeof(tag), "layer_%02d_", static_cast<int>(set - 1));
        }
        for (int k = 0; k < 6; ++k)
        {
          const bool needed = n > 0 &&
            (k < 2 || (k == 2 && c.depthMoment) || (k == 3 && c.opticalDepth) ||
              (k >= 4 && c.opticalDepthMoments));
          if (!needed)
          {
            continue;
          }
          const vtkIdType values = static_cast<vtkIdType>(image.width) * comps[k] * n;
          auto* a = pd ? vtkFloatArray::SafeDownCast(pd->GetArray((std::string(tag) + names[k]).c_str())) : nullptr;
          if (a && a->GetNumberOfValues() >= values)
          {
            channels[set][static_cast<std::size_t>(k)] = a->GetPointer(0);
            continue;
          }
          // Still take part in the gathers (collective), with the error agreed after.
          standIns.emplace_back(static_cast<std::size_t>(values), 0.0f);
          channels[set][static_cast<std::size_t>(k)] = standIns.back().data();
          if (localError.empty())
          {
            localError = "the Catalyst pipeline left no " + std::string(tag) + names[k] +
              " for view " + std::to_string(v);
            localCode = RAF_INSITU_ERROR_CATALYST;
          }
        }
      }
      auto channelsOf = [&](const std::array<const float*, 6>& set)
      {
        ViewImage::Channels ch;
        ch.attenuation = set[0];
        ch.transmittance = set[1];
        ch.depthMoment = c.depthMoment ? set[2] : nullptr;
        ch.opticalDepth = c.opticalDepth ? set[3] : nullptr;
        ch.moment1 = c.opticalDepthMoments ? set[4] : nullptr;
        ch.moment2 = c.opticalDepthMoments ? set[5] : nullptr;
        return ch;
      };
      const ViewImage::Channels whole = channelsOf(channels[0]);
      image.attenuation = whole.attenuation;
      image.transmittance = whole.transmittance;
      image.depthMoment = whole.depthMoment;
      image.opticalDepth = whole.opticalDepth;
      image.moment1 = whole.moment1;
      image.moment2 = whole.moment2;
      for (std::size_t set = 1; set < sets; ++set)
      {
        image.layers.push_back(channelsOf(channels[set]));
      }
      this->Ctx.delivery->deliver(step, time, static_cast<int>(v), p, image, "catalyst",
        value("raf_timings", 0), f, writing, localError, localCode);
    }
  }

  /// Hands the sink to the script's support module (`set_adaptor_sink`), or takes it back
  /// (before the backend goes, so that no script can call into a deleted backend).
  void setSink(bool on)
  {
    vtkPythonScopeGilEnsurer gil;
    PyObject* fn = nullptr;
    if (on)
    {
      PyObject* capsule = PyCapsule_New(this, CapsuleName, nullptr);
      fn = capsule ? PyCFunction_New(&TakeViewMethod, capsule) : nullptr;
      Py_XDECREF(capsule);
    }
    PyObject* support = PyImport_ImportModule("raf_catalyst_support");
    PyObject* result = support && (fn || !on)
      ? PyObject_CallMethod(support, "set_adaptor_sink", "O", fn ? fn : Py_None)
      : nullptr;
    const bool done = result != nullptr;
    if (!done)
    {
      PyErr_Clear();
    }
    Py_XDECREF(result);
    Py_XDECREF(support);
    Py_XDECREF(fn);
    if (on && !done)
    {
      fail(RAF_INSITU_ERROR_CATALYST,
        "the Catalyst script's support module (raf_catalyst_support) takes no adaptor sink");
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
  std::vector<vtkSmartPointer<vtkImageData>> Taken; ///< this step's views (take)
  /// The ghost cells of the last channel read with its ghosts, for its memory box and owned
  /// points (the same every step unless the decomposition changes).
  vtkSmartPointer<vtkUnsignedCharArray> Ghosts;
  Extent GhostsBox{ { 0, -1, 0, -1, 0, -1 } }, GhostsOwn{ { 0, -1, 0, -1, 0, -1 } };
};

PyObject* takeView(PyObject* self, PyObject* args)
{
  auto* backend = static_cast<CatalystBackend*>(PyCapsule_GetPointer(self, CapsuleName));
  int view = 0;
  PyObject* object = nullptr;
  if (!backend || !PyArg_ParseTuple(args, "iO", &view, &object))
  {
    return nullptr;
  }
  auto* algorithm =
    vtkAlgorithm::SafeDownCast(vtkPythonUtil::GetPointerFromObject(object, "vtkAlgorithm"));
  if (!algorithm)
  {
    return nullptr; // GetPointerFromObject set the TypeError
  }
  try
  {
    backend->take(view, algorithm);
  }
  catch (const std::exception& e)
  {
    PyErr_SetString(PyExc_ValueError, e.what());
    return nullptr;
  }
  Py_RETURN_NONE;
}
}
}
}

extern "C" __attribute__((visibility("default"))) raf::insitu::Backend*
raf_insitu_new_catalyst_backend()
{
  return new raf::insitu::CatalystBackend();
}
