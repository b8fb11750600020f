# The cost of one legacy Catalyst call by itself (the fixed part of a Catalyst rendered step):
# catalyst_call_cost with empty_pipeline.py (see run.py --catalyst-call-cost).
add_executable(catalyst_call_cost catalyst_call_cost.cxx)
target_link_libraries(catalyst_call_cost PRIVATE
  ParaView::Catalyst ParaView::PythonCatalyst VTK::CommonCore VTK::CommonDataModel
  VTK::ParallelMPI MPI::MPI_CXX)
