# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
find_package(GTest REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
include(GoogleTest)

# One binary, files mirroring mesher/src. AFD_CORPUS_DIR points at the shared
# external corpus (../shared/corpus beside the checkout); tests that need it skip
# with a message when it is absent.
add_executable(afd_tests
  support/test_util.cpp
  test_geometry.cpp
  test_validate.cpp
  test_size_field.cpp
  test_boundary_nodes.cpp
  test_interior_front.cpp
  test_frontal_delaunay.cpp
  test_predicates.cpp
  test_triangulation.cpp
  test_smoothing.cpp
  test_quality.cpp
  test_quads.cpp
  test_mesher.cpp
  test_paper_method.cpp
  test_mesh_check.cpp
  test_point_locator.cpp
  test_io.cpp
  test_read_dxf.cpp
  test_curves.cpp
  test_analysis.cpp
  test_transition_elements.cpp
  test_partition.cpp
  test_share.cpp
  test_initial_stress.cpp
  test_cli.cpp
  test_corpus.cpp
  test_robustness.cpp
  test_error_estimators.cpp
)
target_include_directories(afd_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Eigen: the transition elements' patch test solves its own small system.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_link_libraries(afd_tests PRIVATE afd::mesher afd::error_estimators nlohmann_json::nlohmann_json Eigen3::Eigen
                                        GTest::gtest GTest::gtest_main)
target_compile_definitions(afd_tests PRIVATE
  AFD_CORPUS_DIR="${PROJECT_SOURCE_DIR}/../shared/corpus"
  AFD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AFD_CLI_PATH="$<TARGET_FILE:afdmesh>")
afd_set_warnings(afd_tests)
add_dependencies(afd_tests afdmesh)
gtest_discover_tests(afd_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
