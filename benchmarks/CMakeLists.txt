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

# bench_transfer: RemeshTransfer::interpolate of a P2 and a Q2 field against deal.II's
# VectorTools::point_values with RemotePointEvaluation on the same points, and the
# remesh step's time split (deal.II only).
if(AFD_WITH_DEALII)
  # (find_package again: deal.II's configuration variables are directory-scoped.)
  find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
  add_executable(bench_transfer bench_transfer.cpp)
  deal_ii_setup_target(bench_transfer)
  # deal_ii_setup_target uses the plain signature of target_link_libraries, so this does too.
  target_link_libraries(bench_transfer afd_solver_bridge afd::cli_rules)
endif()
