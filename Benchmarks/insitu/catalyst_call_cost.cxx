// What one call of legacy Catalyst costs by itself: vtkCPProcessor::CoProcess on a
// vtkCPPythonScriptV2Pipeline whose script does nothing (a producer on the channel, an empty
// catalyst_execute), called as the RAF adaptor's Catalyst path calls it (ForceOutput: the
// adaptor triggers the step itself; a vtkImageData channel of one Gray-Scott block, float64,
// zero-copy). This is the part of a Catalyst rendered step no pipeline script can remove: the
// v2 helper's producer update, its trigger check, the Python call into the script and the
// extracts pass.
//
//   catalyst_call_cost SCRIPT [CALLS] [NX NY NZ]
//
// Prints, per rank, the median and the minimum of CALLS timed calls (after 5 untimed ones).
#include "vtkCPDataDescription.h"
#include "vtkCPInputDataDescription.h"
#include "vtkCPProcessor.h"
#include "vtkCPPythonScriptV2Pipeline.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkMPI.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv)
{
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (argc < 2)
  {
    if (rank == 0)
    {
      std::fprintf(stderr, "usage: catalyst_call_cost SCRIPT [CALLS] [NX NY NZ]\n");
    }
    MPI_Finalize();
    return 2;
  }
  const int calls = argc > 2 ? std::max(1, std::atoi(argv[2])) : 200;
  int n[3] = { 64, 64, 64 };
  for (int a = 0; a < 3 && argc > 3 + a; ++a)
  {
    n[a] = std::max(2, std::atoi(argv[3 + a]));
  }
  int code = 0;
  {
    // x-slabs of the whole grid, one per rank (as the Gray-Scott example's 2 x 1 x 1 on 2).
    const int x0 = n[0] * rank / size, x1 = std::max(x0, n[0] * (rank + 1) / size - 1);
    vtkNew<vtkImageData> block;
    block->SetExtent(x0, x1, 0, n[1] - 1, 0, n[2] - 1);
    vtkNew<vtkDoubleArray> v;
    v->SetName("v");
    v->SetNumberOfTuples(block->GetNumberOfPoints());
    v->Fill(0.25);
    block->GetPointData()->AddArray(v);
    int whole[6] = { 0, n[0] - 1, 0, n[1] - 1, 0, n[2] - 1 };

    vtkNew<vtkCPProcessor> processor;
    MPI_Comm comm = MPI_COMM_WORLD;
    vtkMPICommunicatorOpaqueComm opaque(&comm);
    processor->Initialize(opaque);
    vtkNew<vtkCPPythonScriptV2Pipeline> pipeline;
    if (!pipeline->Initialize(argv[1]))
    {
      std::fprintf(stderr, "catalyst_call_cost: cannot prepare %s\n", argv[1]);
      code = 1;
    }
    else
    {
      processor->AddPipeline(pipeline);
      std::vector<double> t;
      for (int i = 0; i < calls + 5; ++i)
      {
        vtkNew<vtkCPDataDescription> dd;
        dd->AddInput("input");
        dd->SetTimeData(0.1 * i, i);
        dd->SetForceOutput(true);
        auto* idd = dd->GetInputDescriptionByName("input");
        idd->SetWholeExtent(whole);
        idd->SetGrid(block);
        MPI_Barrier(MPI_COMM_WORLD);
        const auto a = std::chrono::steady_clock::now();
        processor->CoProcess(dd);
        const auto b = std::chrono::steady_clock::now();
        if (i >= 5)
        {
          t.push_back(std::chrono::duration<double>(b - a).count());
        }
      }
      std::sort(t.begin(), t.end());
      for (int r = 0; r < size; ++r)
      {
        if (r == rank)
        {
          std::printf("rank %d: CoProcess of %s: median %.1f us, minimum %.1f us (%d calls)\n",
            rank, argv[1], 1e6 * t[t.size() / 2], 1e6 * t.front(), calls);
          std::fflush(stdout);
        }
        MPI_Barrier(MPI_COMM_WORLD);
      }
    }
    processor->Finalize();
  }
  MPI_Finalize();
  return code;
}
