# Distributed RAF over MPI, still without VTK: boundary exchange, error agreement, the schedule
# executor (2-3 swap, direct send, gather) and the whole distributed computation.
add_library(raf_parallel STATIC
  rafDistributedRaf.cxx
  rafMpiBoundaryExchange.cxx
  rafMpiCompositor.cxx
  rafMpiErrors.cxx
  rafMpiGatherStrings.cxx
  rafPieceLayout.cxx
  rafResultFields.cxx)
target_include_directories(raf_parallel PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(raf_parallel PUBLIC raf_core raf_io MPI::MPI_C)
find_package(Threads REQUIRED)
target_link_libraries(raf_parallel PUBLIC Threads::Threads)
set_target_properties(raf_parallel PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(raf_parallel PRIVATE -Wall -Wextra)
