# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# A project outside afdmesh's tree that uses the installed package, as a user's would:
#   cmake -S tests/install -B build/install-test/build -DCMAKE_PREFIX_PATH=<prefix>
# scripts/test.sh installs afdmesh into build/install-test/prefix, builds this against
# it and runs the programs. They are also the snippets of docs/using-from-cpp.md.
cmake_minimum_required(VERSION 3.18)
project(afdmesh_install_test LANGUAGES CXX)

option(AFD_INSTALL_TEST_BRIDGE "Also use the component bridge (afdmesh built with deal.II)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(AFD_INSTALL_TEST_BRIDGE)
  find_package(afdmesh 0.1 CONFIG REQUIRED COMPONENTS bridge)
else()
  find_package(afdmesh 0.1 CONFIG REQUIRED)
endif()
message(STATUS "afdmesh ${afdmesh_VERSION} in ${afdmesh_DIR} (bridge built: ${afdmesh_WITH_BRIDGE})")

# Mesh a domain, check it, write it (afd::mesher only).
add_executable(mesh_domain mesh_domain.cpp)
target_link_libraries(mesh_domain PRIVATE afd::mesher)

if(AFD_INSTALL_TEST_BRIDGE)
  # estimate -> sizes -> remesh -> transfer in a loop of one's own (no deal.II header).
  add_executable(remesh_loop remesh_loop.cpp)
  target_link_libraries(remesh_loop PRIVATE afd::bridge_core)

  # afd::Mesh -> dealii::Triangulation<2>: the one deal.II translation unit here.
  # afd::solver_bridge brings deal.II's include directories, definitions and library;
  # deal_ii_setup_target adds deal.II's compiler and linker flags, as in deal.II's
  # tutorial programs. (It links with the plain signature of target_link_libraries,
  # so this target uses the plain one too.)
  add_executable(to_triangulation to_triangulation.cpp)
  deal_ii_setup_target(to_triangulation)
  target_link_libraries(to_triangulation afd::solver_bridge)
endif()

# The deal.II tutorial examples/step6_remesh is a project of its own, built the same
# way against the package (find_package(afdmesh 0.1 CONFIG REQUIRED COMPONENTS bridge),
# deal_ii_setup_target): scripts/test.sh configures that folder directly, as a user who
# copies the tutorial would.
