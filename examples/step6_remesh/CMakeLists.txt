# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# step6_remesh: deal.II's step-6 with afdmesh's remeshing (README.md in this folder).
# Inside afdmesh's tree (AFD_WITH_DEALII=ON) it links the in-tree bridge. On its own,
# as a user's project, it finds the installed package:
#   cmake -S examples/step6_remesh -B build-step6 -DCMAKE_PREFIX_PATH=<afdmesh prefix>
# (scripts/test.sh builds it that way against the package it installs).
cmake_minimum_required(VERSION 3.18)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(step6_remesh LANGUAGES CXX)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  # COMPONENTS bridge finds deal.II too and so defines deal_ii_setup_target.
  find_package(afdmesh 0.1 CONFIG REQUIRED COMPONENTS bridge)
  set(step6_bridge afd::solver_bridge)
else()
  # (find_package again: deal.II's configuration variables are directory-scoped.)
  find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
  set(step6_bridge afd_solver_bridge)
endif()

add_executable(step6_remesh step6_remesh.cc)
deal_ii_setup_target(step6_remesh)
# deal_ii_setup_target uses the plain signature of target_link_libraries, so this does too.
target_link_libraries(step6_remesh ${step6_bridge})
