# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# The deal.II bridge. Two libraries so that deal.II stays where it is needed:
# - afd_bridge_core: field transfer and the adaptive loop, on afd::Mesh only;
# - afd_solver_bridge: afd::Mesh -> dealii::Triangulation<2>, the nodal P1/Q1 space,
#   a Poisson solve, error norms and the Kelly wrapper (the one deal.II source).
# deal_ii_setup_target is called on every executable that includes deal.II headers;
# the project's compiler flags are kept (no deal_ii_initialize_cached_variables).
# afd_solver_bridge gets deal.II's usage requirements from afd::dealii instead
# (cmake/AfdDealII.cmake), so that the installed library carries a deal.II link a
# consumer can resolve (deal_ii_setup_target would export the bare name deal.ii and
# keep deal.II's include directories private).
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
include(AfdDealII)
afd_dealii_flavour(AFD_DEALII_FLAVOUR)
set(AFD_DEALII_FLAVOUR ${AFD_DEALII_FLAVOUR} PARENT_SCOPE)
afd_dealii_target(${AFD_DEALII_FLAVOUR})

add_library(afd_bridge_core
  src/field_transfer.cpp
  src/adaptive_loop.cpp
  src/state_transfer.cpp
)
afd_library(afd_bridge_core bridge_core)
target_link_libraries(afd_bridge_core PUBLIC afd::mesher afd::error_estimators)

add_library(afd_solver_bridge src/dealii_mesh.cpp src/elasticity.cpp src/lagrange_evaluation.cpp src/remesh_transfer.cpp
  src/remesh_transfer_distributed.cpp)
afd_library(afd_solver_bridge solver_bridge)
target_link_libraries(afd_solver_bridge PUBLIC afd::dealii afd::bridge_core)
# deal.II's compiler flags on the bridge's own sources, as deal_ii_setup_target sets them
# (its consumers get them from their own deal_ii_setup_target).
separate_arguments(afd_dealii_flags UNIX_COMMAND
  "${DEAL_II_CXX_FLAGS} ${DEAL_II_CXX_FLAGS_${AFD_DEALII_FLAVOUR}}")
target_compile_options(afd_solver_bridge PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${afd_dealii_flags}>)
# MPI: fully distributed triangulations, Trilinos solves, the loop under mpirun.
target_sources(afd_solver_bridge PRIVATE src/distributed.cpp)

# The L-shape test problem of the tests and examples/lshape_adaptive: headers of their
# own (<afd/problems/...>), not installed.
add_library(afd_bridge_problems INTERFACE)
target_include_directories(afd_bridge_problems INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/problems)
target_link_libraries(afd_bridge_problems INTERFACE afd::mesher)

if(AFD_BUILD_TESTS)
  # This directory is added before the top level's enable_testing().
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # A separate binary: the core suite (afd_tests) builds without deal.II.
  add_executable(afd_bridge_tests
    tests/test_field_transfer.cpp
    tests/test_adaptive_loop.cpp
    tests/test_dealii_mesh.cpp
    tests/test_curve_manifolds.cpp
    tests/test_elasticity.cpp
    tests/test_state_transfer.cpp
    tests/test_staging.cpp
    tests/test_remesh_transfer.cpp
    tests/test_lagrange_evaluation.cpp
  )
  deal_ii_setup_target(afd_bridge_tests)
  target_link_libraries(afd_bridge_tests afd_solver_bridge afd_bridge_problems GTest::gtest GTest::gtest_main)
  # test_lagrange_evaluation tests a private header of the bridge.
  target_include_directories(afd_bridge_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  gtest_discover_tests(afd_bridge_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)

  # The MPI suite has its own main (MPI is initialised before the tests) and runs
  # under mpiexec with 1, 2 and 4 processes. As root (CI) Open MPI needs
  # --allow-run-as-root, and --oversubscribe lets 4 ranks run on any machine; the
  # environment also disables the single-copy transport, which containers often
  # forbid. TIMEOUT: a rank that fails while the other waits in a collective must
  # not hang the suite.
  add_executable(afd_distributed_tests tests/test_distributed.cpp tests/test_distributed_meshing.cpp)
  deal_ii_setup_target(afd_distributed_tests)
  target_link_libraries(afd_distributed_tests afd_solver_bridge afd_bridge_problems GTest::gtest)
  set(AFD_MPIEXEC "${MPIEXEC_EXECUTABLE}")
  if(NOT AFD_MPIEXEC)
    set(AFD_MPIEXEC "${DEAL_II_MPIEXEC}")
  endif()
  foreach(n_ranks 1 2 4)
    add_test(NAME Distributed.np${n_ranks}
      COMMAND ${AFD_MPIEXEC} -np ${n_ranks} --allow-run-as-root --oversubscribe
              $<TARGET_FILE:afd_distributed_tests>)
    set_tests_properties(Distributed.np${n_ranks} PROPERTIES TIMEOUT 600
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
  endforeach()
endif()

# The package's component "bridge": an export set of its own, loaded (and deal.II found)
# only when a consumer asks for it.
include(GNUInstallDirs)
install(TARGETS afd_bridge_core afd_solver_bridge EXPORT afdmeshBridgeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT afdmeshBridgeTargets NAMESPACE afd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/afdmesh)
install(FILES ${PROJECT_SOURCE_DIR}/cmake/AfdDealII.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/afdmesh)
install(DIRECTORY include/afd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
