# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Benchmark programs: plain timing CLIs that report medians (kept apart from the tests),
# arguments parsed by CLI11 as the command line does.

# bench_triangulation: incremental CDT insertion rates (10^4..10^6 points), a second
# batch after boundary constraints, and PointLocator query times.
add_executable(bench_triangulation bench_triangulation.cpp)
target_link_libraries(bench_triangulation PRIVATE afd::mesher afd::cli_rules)
afd_set_warnings(bench_triangulation)

# bench_pipeline: the whole pipeline on the unit square at uniform h, 10^4..10^6
# triangles, stage by stage, with peak memory per triangle (one child process a size).
add_executable(bench_pipeline bench_pipeline.cpp)
target_link_libraries(bench_pipeline PRIVATE afd::mesher afd::cli_rules)
afd_set_warnings(bench_pipeline)
