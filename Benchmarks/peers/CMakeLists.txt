# The benchmark against peers and limits (Benchmarks/peers/run_all.py drives these).
# IceT ships with ParaView; only its core and MPI layer are used (no OpenGL).
add_executable(rafIcetBench rafIcetBench.cxx)
target_link_libraries(rafIcetBench PRIVATE raf_parallel raf_bench_common ParaView::vtkIceTCore ParaView::vtkIceTMPI)
get_target_property(_raf_icet_includes ParaView::icet INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(rafIcetBench PRIVATE ${_raf_icet_includes})

add_executable(rafLimits rafLimits.cxx)
target_link_libraries(rafLimits PRIVATE raf_parallel raf_bench_common)

add_executable(rafScheduleModel rafScheduleModel.cxx)
target_link_libraries(rafScheduleModel PRIVATE raf_core raf_bench_common)
