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

# bench_mesh_call: afdmesh.mesh(points, segments, h) of the Python module done in C++,
# one timed call per line; benchmarks/python_vs_cpp.py alternates it with the Python call.
add_executable(bench_mesh_call bench_mesh_call.cpp)
target_link_libraries(bench_mesh_call PRIVATE afd::mesher afd::cli_rules)
afd_set_warnings(bench_mesh_call)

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
  # bench_distributed_mesh: meshing on MPI ranks, the same triangles per rank on any
  # number of them (benchmarks/mpi_weak_scaling.py).
  add_executable(bench_distributed_mesh bench_distributed_mesh.cpp)
  deal_ii_setup_target(bench_distributed_mesh)
  target_link_libraries(bench_distributed_mesh afd_solver_bridge)
endif()

# quality_probe: an input's size field (gridded for Gmsh's size callback) and afdmesh's
# quality measures of any triangle mesh, for benchmarks/quality_vs_gmsh.py.
add_executable(quality_probe quality_probe.cpp)
target_link_libraries(quality_probe PRIVATE afd::mesher afd::cli_rules)
afd_set_warnings(quality_probe)
if(AFD_BUILD_TESTS)
  # Its measures on an equilateral triangle of edge h (the unit square's h = 0.02), and a
  # malformed mesh file refused with a message.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/equilateral_mesh.txt "3 1\n0 0\n0.02 0\n0.01 0.017320508075688773\n0 1 2\n")
  add_test(NAME QualityProbe.MeasuresAnEquilateralTriangle
           COMMAND quality_probe measure ${PROJECT_SOURCE_DIR}/examples/inputs/unit_square.json
                   ${CMAKE_CURRENT_BINARY_DIR}/equilateral_mesh.txt)
  set_tests_properties(QualityProbe.MeasuresAnEquilateralTriangle PROPERTIES PASS_REGULAR_EXPRESSION
    "\"triangles\": 1, \"mean_f\": 0\\.00000[0-9].*\"min_angle\": 60\\.0000.*\"in_range\": 1\\.000000, \"n_edges\": 3")
  add_test(NAME QualityProbe.RefusesAMalformedMesh
           COMMAND quality_probe measure ${PROJECT_SOURCE_DIR}/examples/inputs/unit_square.json
                   ${PROJECT_SOURCE_DIR}/examples/inputs/unit_square.json)
  set_tests_properties(QualityProbe.RefusesAMalformedMesh PROPERTIES PASS_REGULAR_EXPRESSION
    "quality_probe: .*unit_square\\.json.*cannot read the counts")
endif()
