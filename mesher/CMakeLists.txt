# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
find_package(nanoflann REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
# The parts of a decomposed domain are meshed on std::thread (mesher.cpp says why not TBB).
find_package(Threads REQUIRED)

# Sources by room (the README's Layout section), the pipeline's stages in the order
# mesher.cpp runs them.
add_library(afd_mesher
  src/core/errors.cpp
  src/core/mesh.cpp
  src/core/predicates.cpp
  src/core/point_locator.cpp
  src/domain/geometry.cpp
  src/domain/validate.cpp
  src/sizing/size_field.cpp
  src/sizing/boundary_size.cpp
  src/sizing/derived_size.cpp
  src/sizing/region_size.cpp
  src/pipeline/canonical_frame.cpp
  src/pipeline/boundary_nodes.cpp
  src/pipeline/narrow_gaps.cpp
  src/pipeline/regions.cpp
  src/pipeline/triangulation.cpp
  src/pipeline/interior_front.cpp
  src/pipeline/frontal_delaunay.cpp
  src/pipeline/smoothing.cpp
  src/pipeline/improvement.cpp
  src/pipeline/quality.cpp
  src/pipeline/partition.cpp
  src/pipeline/share.cpp
  src/quads/quads.cpp
  src/quads/matching.cpp
  src/quads/assembly.cpp
  src/quads/split.cpp
  src/quads/mixed_smoothing.cpp
  src/mesher.cpp
  src/paper_method.cpp
  src/check/mesh_check.cpp
  src/check/triangle_check.cpp
  src/analysis/higher_order.cpp
  src/analysis/stages.cpp
  src/analysis/bc_interpolation.cpp
  src/analysis/initial_stress.cpp
  src/io/read_poly.cpp
  src/io/read_json.cpp
  src/io/read_dxf.cpp
  src/io/read_density.cpp
  src/io/write_msh.cpp
  src/io/write_vtu.cpp
  src/io/write_svg.cpp
  src/io/write_report.cpp
  src/io/write_analysis.cpp
)
afd_library(afd_mesher mesher)
target_include_directories(afd_mesher PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# <afd/version.h>, generated from the project's version, beside the public headers.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/afd/version.h @ONLY)
target_include_directories(afd_mesher PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
# nanoflann and nlohmann_json are header-only and used in the sources only; as this is a
# static library they still appear in its exported link interface ($<LINK_ONLY:...>),
# so the package config finds them (cmake/afdmeshConfig.cmake.in).
target_link_libraries(afd_mesher PRIVATE nanoflann::nanoflann nlohmann_json::nlohmann_json)
target_link_libraries(afd_mesher PUBLIC Threads::Threads)

# Option checks shared by the command-line programs (afdmesh, examples, benchmarks);
# header-only, not installed.
add_library(afd_cli_rules INTERFACE)
add_library(afd::cli_rules ALIAS afd_cli_rules)
target_include_directories(afd_cli_rules INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(afd_cli_rules INTERFACE CLI11::CLI11)

add_executable(afdmesh cli/main.cpp)
target_link_libraries(afdmesh PRIVATE afd::mesher afd::cli_rules)
afd_set_warnings(afdmesh)

include(GNUInstallDirs)
install(TARGETS afd_mesher afdmesh EXPORT afdmeshTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/afd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/afd/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/afd)
