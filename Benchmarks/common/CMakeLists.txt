# Helpers the benchmark programs share (header only): clock, test signal, argument lists,
# MPI reductions, ping-pong.
add_library(raf_bench_common INTERFACE)
target_include_directories(raf_bench_common INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(raf_bench_common INTERFACE MPI::MPI_C)
