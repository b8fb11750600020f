#include "vtkRAFOutputFields.h"

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"

namespace vtkRAFOutputFields
{
namespace
{
std::vector<double> values(vtkFieldData* fd, const char* name)
{
  std::vector<double> out;
  vtkDataArray* a = fd ? fd->GetArray(name) : nullptr;
  if (a)
  {
    for (vtkIdType t = 0; t < a->GetNumberOfTuples(); ++t)
    {
      for (int k = 0; k < a->GetNumberOfComponents(); ++k)
      {
        out.push_back(a->GetComponent(t, k));
      }
    }
  }
  return out;
}
}

void Write(vtkFieldData* fd, const raf::OutputFields& fields)
{
  for (const raf::FieldArray& f : raf::packOutputFields(fields))
  {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(f.name.c_str());
    a->SetNumberOfComponents(f.components);
    a->SetNumberOfTuples(static_cast<vtkIdType>(f.values.size() / static_cast<std::size_t>(f.components)));
    for (std::size_t i = 0; i < f.values.size(); ++i)
    {
      a->SetValue(static_cast<vtkIdType>(i), f.values[i]);
    }
    fd->RemoveArray(f.name.c_str());
    fd->AddArray(a);
  }
  auto order = vtkSmartPointer<vtkStringArray>::New();
  order->SetName("raf_row_order");
  order->InsertNextValue(fields.rowOrder);
  fd->RemoveArray("raf_row_order");
  fd->AddArray(order);
}

raf::OutputFields Read(vtkFieldData* fd)
{
  return raf::unpackOutputFields(
    [fd](const char* name) { return values(fd, name); }, String(fd, "raf_row_order"));
}

bool HasRange(vtkFieldData* fd)
{
  return raf::hasRange([fd](const char* name) { return values(fd, name); });
}

std::string String(vtkFieldData* fd, const char* name)
{
  auto* a = fd ? vtkStringArray::SafeDownCast(fd->GetAbstractArray(name)) : nullptr;
  return a && a->GetNumberOfValues() > 0 ? a->GetValue(0) : std::string();
}
}
