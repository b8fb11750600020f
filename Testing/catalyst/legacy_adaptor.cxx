// A simulation adaptor in the style of ParaView's legacy Catalyst examples (vtkCPProcessor with
// a Python pipeline), written for the tests: an analytic field on a global grid of
// NX x NY x NZ points, decomposed into x-slabs, handed to the RAF Catalyst script as
//   image        - one vtkImageData per rank; every slab overlaps its right neighbour by one
//                  cell (two point layers), as in ParaView's image-data example;
//   imageN       - the same, overlapping by N cells (N + 1 point layers; image2, image3, ...);
//   unstructured - a vtkUnstructuredGrid of hexahedra per rank (slabs sharing boundary points);
//   multiblock   - a vtkMultiBlockDataSet of two image blocks per rank (adjacent, sharing points);
//   partitioned  - a vtkPartitionedDataSet of two image partitions per rank, overlapping each
//                  other by one cell, the second one overlapping the right neighbour by one;
//   apart        - (an error) a vtkPartitionedDataSet of two image partitions per rank that are
//                  not adjacent: the grid cut into 2 x ranks slabs sharing points, rank r
//                  holding slabs r and r + ranks (the compositor needs each rank's pieces to
//                  form one box);
//   empty-last   - image slabs sharing points over all ranks but the last, which hands an
//                  empty vtkImageData (no points, no arrays, no whole extent: it has nothing);
//   empty-first  - the same, rank 0 (the one writing the store) empty;
//   gap          - (an error) image slabs, every rank but the first starting two layers late;
//   misnamed     - (an error) image slabs sharing points, the last rank calling its array "g";
//   two-errors   - (errors) image slabs sharing points: rank 0 calls its array "g", every odd
//                  rank hands "f" as cell data (the cell-centred field of many simulations),
//                  the others are right.
// LOADER picks how the script is loaded: v1 (vtkCPPythonScriptPipeline, the default), v2
// (vtkCPPythonScriptV2Pipeline) or detect (vtkCPPythonPipeline::CreateAndInitializePipeline,
// which reads the script's first line for its version; rank 0 prints the class it made).
// Rank 0 also writes the whole field as a legacy VTK file, for the offline store to compare to.
//
//   legacy_adaptor MODE SCRIPT STEPS WHOLE_FIELD.vtk [LOADER]
#include "vtkCPDataDescription.h"
#include "vtkCPInputDataDescription.h"
#include "vtkCPProcessor.h"
#include "vtkCPPythonPipeline.h"
#include "vtkCPPythonScriptPipeline.h"
#include "vtkCPPythonScriptV2Pipeline.h"
#include "vtkCellData.h"
#include "vtkCellType.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkUnstructuredGrid.h"

#include <mpi.h>

#include <algorithm>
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

/// Slab [x0, x1] of the field as image data: the array as point data, or (`cells`) the same
/// values at the cells' lower corners as cell data.
vtkSmartPointer<vtkImageData> image(int x0, int x1, int step, const char* name = "f",
  bool cells = false)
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
  if (cells)
  {
    vtkNew<vtkDoubleArray> c;
    c->SetName(name);
    c->SetNumberOfTuples(img->GetNumberOfCells());
    n = 0;
    for (int k = 0; k + 1 < NZ; ++k)
      for (int j = 0; j + 1 < NY; ++j)
        for (int i = x0; i < x1; ++i)
        {
          c->SetValue(n++, field(i, j, k, step));
        }
    img->GetCellData()->AddArray(c);
    return img;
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
  const std::string mode = argc > 1 ? argv[1] : "";
  const std::string loader = argc > 5 ? argv[5] : "v1";
  // imageN: slabs overlapping by N cells ("image" alone: one)
  int overlap = -1;
  if (mode.compare(0, 5, "image") == 0)
  {
    overlap = mode.size() == 5 ? 1 : std::atoi(mode.c_str() + 5);
  }
  const bool known = overlap >= 1 || mode == "unstructured" || mode == "multiblock" ||
    mode == "partitioned" || mode == "apart" ||
    mode == "empty-last" || mode == "empty-first" || mode == "gap" || mode == "misnamed" || mode == "two-errors";
  if ((argc != 5 && argc != 6) || !known ||
    (loader != "v1" && loader != "v2" && loader != "detect"))
  {
    if (rank == 0)
    {
      std::fprintf(stderr, "usage: legacy_adaptor image[N]|unstructured|multiblock|partitioned|apart|"
                           "empty-last|empty-first|gap|misnamed|two-errors SCRIPT STEPS WHOLE.vtk [v1|v2|detect]\n");
    }
    MPI_Finalize();
    return 2;
  }
  const int steps = std::atoi(argv[3]);
  int status = 0;
  {
    vtkNew<vtkCPProcessor> processor;
    processor->Initialize();
    vtkSmartPointer<vtkCPPythonPipeline> pipeline;
    if (loader == "detect")
    {
      pipeline = vtkCPPythonPipeline::CreateAndInitializePipeline(argv[2]);
      if (pipeline && rank == 0)
      {
        std::printf("legacy_adaptor: the script's first line made a %s\n", pipeline->GetClassName());
        std::fflush(stdout);
      }
    }
    else if (loader == "v2")
    {
      auto v2 = vtkSmartPointer<vtkCPPythonScriptV2Pipeline>::New();
      pipeline = v2->Initialize(argv[2]) ? v2 : nullptr;
    }
    else
    {
      auto v1 = vtkSmartPointer<vtkCPPythonScriptPipeline>::New();
      pipeline = v1->Initialize(argv[2]) ? v1 : nullptr;
    }
    if (!pipeline)
    {
      std::fprintf(stderr, "rank %d: cannot load %s\n", rank, argv[2]);
      status = 1;
    }
    else
    {
      processor->AddPipeline(pipeline);
    }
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
      if (overlap >= 1)
      {
        // N cells of overlap with the right neighbour: N + 1 more point layers.
        input->SetGrid(image(x0, std::min(NX - 1, x1 + 1 + overlap), step));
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
      else if (mode == "empty-last" || mode == "empty-first")
      {
        const int none = mode == "empty-last" ? size - 1 : 0;
        if (size > 1 && rank == none)
        {
          input->SetGrid(vtkSmartPointer<vtkImageData>::New());
        }
        else
        {
          slab(size > 1 && rank > none ? rank - 1 : rank, std::max(1, size - 1), x0, x1);
          input->SetGrid(image(x0, std::min(NX - 1, x1 + 1), step));
          input->SetWholeExtent(0, NX - 1, 0, NY - 1, 0, NZ - 1);
        }
      }
      else if (mode == "two-errors")
      {
        const char* name = rank == 0 ? "g" : "f";
        input->SetGrid(image(x0, std::min(NX - 1, x1 + 1), step, name, rank % 2 == 1));
        input->SetWholeExtent(0, NX - 1, 0, NY - 1, 0, NZ - 1);
      }
      else if (mode == "partitioned")
      {
        vtkNew<vtkPartitionedDataSet> parts;
        const int mid = (x0 + x1) / 2;
        parts->SetNumberOfPartitions(2);
        parts->SetPartition(0, image(x0, mid + 1, step));
        parts->SetPartition(1, image(mid, std::min(NX - 1, x1 + 2), step));
        input->SetGrid(parts);
      }
      else if (mode == "apart")
      {
        vtkNew<vtkPartitionedDataSet> parts;
        parts->SetNumberOfPartitions(2);
        for (unsigned int half = 0; half < 2; ++half)
        {
          int p0, p1;
          slab(rank + static_cast<int>(half) * size, 2 * size, p0, p1);
          parts->SetPartition(half, image(p0, std::min(NX - 1, p1 + 1), step));
        }
        input->SetGrid(parts);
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
