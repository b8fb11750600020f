// A simulation adaptor in the style of ParaView's legacy Catalyst examples (vtkCPProcessor with
// a vtkCPPythonScriptPipeline, the v1 script protocol), written for the tests: an analytic field
// on a global grid of NX x NY x NZ points, decomposed into x-slabs, handed to the RAF Catalyst
// script as
//   image        - one vtkImageData per rank; every slab overlaps its right neighbour by one
//                  cell (two point layers), as in ParaView's image-data example;
//   unstructured - a vtkUnstructuredGrid of hexahedra per rank (slabs sharing boundary points);
//   multiblock   - a vtkMultiBlockDataSet of two image blocks per rank (adjacent, sharing points);
//   gap          - (an error) image slabs, every rank but the first starting two layers late;
//   misnamed     - (an error) image slabs sharing points, the last rank calling its array "g".
// Rank 0 also writes the whole field as a legacy VTK file, for the offline store to compare to.
//
//   legacy_adaptor MODE SCRIPT STEPS WHOLE_FIELD.vtk
#include "vtkCPDataDescription.h"
#include "vtkCPInputDataDescription.h"
#include "vtkCPProcessor.h"
#include "vtkCPPythonScriptPipeline.h"
#include "vtkCellType.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkUnstructuredGrid.h"

#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace
{
const int NX = 29, NY = 23, NZ = 19;
const double Spacing[3] = { 0.5, 0.5, 0.5 };

double field(int i, int j, int k, int step)
{
  const double x = Spacing[0] * i, y = Spacing[1] * j, z = Spacing[2] * k;
  return std::sin(0.5 * x + 0.2 * step) * std::cos(0.4 * y) + 0.1 * z * x - 0.05 * y * z;
}

/// Points [x0, x1] of rank r's slab (a disjoint split of the NX points, then grown).
void slab(int rank, int size, int& x0, int& x1)
{
  x0 = (NX * rank) / size;
  x1 = (NX * (rank + 1)) / size - 1;
}

vtkSmartPointer<vtkImageData> image(int x0, int x1, int step, const char* name = "f")
{
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetExtent(x0, x1, 0, NY - 1, 0, NZ - 1);
  img->SetSpacing(Spacing[0], Spacing[1], Spacing[2]);
  img->SetOrigin(0, 0, 0);
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfTuples(img->GetNumberOfPoints());
  vtkIdType n = 0;
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = x0; i <= x1; ++i)
      {
        a->SetValue(n++, field(i, j, k, step));
      }
  img->GetPointData()->AddArray(a);
  return img;
}

vtkSmartPointer<vtkUnstructuredGrid> hexahedra(int x0, int x1, int step)
{
  auto ug = vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkNew<vtkPoints> pts;
  vtkNew<vtkDoubleArray> a;
  a->SetName("f");
  const int nx = x1 - x0 + 1;
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = x0; i <= x1; ++i)
      {
        pts->InsertNextPoint(Spacing[0] * i, Spacing[1] * j, Spacing[2] * k);
        a->InsertNextValue(field(i, j, k, step));
      }
  ug->SetPoints(pts);
  auto id = [&](int i, int j, int k) { return static_cast<vtkIdType>((i - x0) + nx * (j + NY * k)); };
  for (int k = 0; k + 1 < NZ; ++k)
    for (int j = 0; j + 1 < NY; ++j)
      for (int i = x0; i < x1; ++i)
      {
        const vtkIdType c[8] = { id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
          id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1) };
        ug->InsertNextCell(VTK_HEXAHEDRON, 8, c);
      }
  ug->GetPointData()->AddArray(a);
  return ug;
}

void writeWhole(const char* path, int step)
{
  std::ofstream out(path);
  out << "# vtk DataFile Version 3.0\nwhole field\nASCII\nDATASET STRUCTURED_POINTS\n";
  out << "DIMENSIONS " << NX << " " << NY << " " << NZ << "\nORIGIN 0 0 0\nSPACING " << Spacing[0]
      << " " << Spacing[1] << " " << Spacing[2] << "\nPOINT_DATA " << NX * NY * NZ
      << "\nSCALARS f double 1\nLOOKUP_TABLE default\n";
  out.precision(17);
  for (int k = 0; k < NZ; ++k)
    for (int j = 0; j < NY; ++j)
      for (int i = 0; i < NX; ++i)
      {
        out << field(i, j, k, step) << "\n";
      }
}
}

int main(int argc, char** argv)
{
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (argc != 5)
  {
    if (rank == 0)
    {
      std::fprintf(stderr,
        "usage: legacy_adaptor image|unstructured|multiblock|gap|misnamed SCRIPT STEPS WHOLE.vtk\n");
    }
    MPI_Finalize();
    return 2;
  }
  const std::string mode = argv[1];
  const int steps = std::atoi(argv[3]);
  int status = 0;
  {
    vtkNew<vtkCPProcessor> processor;
    processor->Initialize();
    vtkNew<vtkCPPythonScriptPipeline> pipeline;
    if (!pipeline->Initialize(argv[2]))
    {
      std::fprintf(stderr, "rank %d: cannot load %s\n", rank, argv[2]);
      status = 1;
    }
    processor->AddPipeline(pipeline);
    for (int step = 0; step < steps && status == 0; ++step)
    {
      vtkNew<vtkCPDataDescription> description;
      description->AddInput("input");
      description->SetTimeData(0.1 * step, step);
      if (processor->RequestDataDescription(description) == 0)
      {
        continue;
      }
      int x0, x1;
      slab(rank, size, x0, x1);
      vtkCPInputDataDescription* input = description->GetInputDescriptionByName("input");
      if (mode == "image")
      {
        // One cell of overlap with the right neighbour: two more point layers.
        input->SetGrid(image(x0, std::min(NX - 1, x1 + 2), step));
        input->SetWholeExtent(0, NX - 1, 0, NY - 1, 0, NZ - 1);
      }
      else if (mode == "gap")
      {
        input->SetGrid(image(rank > 0 ? x0 + 2 : x0, x1, step));
        input->SetWholeExtent(0, NX - 1, 0, NY - 1, 0, NZ - 1);
      }
      else if (mode == "misnamed")
      {
        input->SetGrid(image(x0, std::min(NX - 1, x1 + 1), step, rank == size - 1 ? "g" : "f"));
        input->SetWholeExtent(0, NX - 1, 0, NY - 1, 0, NZ - 1);
      }
      else if (mode == "unstructured")
      {
        input->SetGrid(hexahedra(x0, std::min(NX - 1, x1 + 1), step));
      }
      else
      {
        vtkNew<vtkMultiBlockDataSet> mb;
        const int mid = (x0 + x1) / 2;
        mb->SetNumberOfBlocks(2);
        mb->SetBlock(0, image(x0, mid, step));
        mb->SetBlock(1, image(mid, std::min(NX - 1, x1 + 1), step));
        input->SetGrid(mb);
      }
      processor->CoProcess(description);
      if (rank == 0 && step == steps - 1)
      {
        writeWhole(argv[4], step);
      }
    }
    processor->Finalize();
  }
  MPI_Finalize();
  return status;
}
