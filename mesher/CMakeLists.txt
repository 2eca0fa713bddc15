find_package(nanoflann REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# Sources in the order of the paper's Figure 1, then the support files.
add_library(afd_mesher
  src/geometry.cpp
  src/validate.cpp
  src/size_field.cpp
  src/boundary_nodes.cpp
  src/boundary_size.cpp
  src/interior_front.cpp
  src/predicates.cpp
  src/triangulation.cpp
  src/smoothing.cpp
  src/quality.cpp
  src/quads.cpp
  src/mesher.cpp
  src/mesh.cpp
  src/mesh_check.cpp
  src/point_locator.cpp
  src/errors.cpp
  src/io_poly.cpp
  src/io_json.cpp
  src/io_density.cpp
  src/output_msh.cpp
  src/output_vtu.cpp
  src/output_svg.cpp
  src/output_report.cpp
  src/higher_order.cpp
  src/stages.cpp
  src/bc_interpolation.cpp
  src/output_analysis.cpp
)
add_library(afd::mesher ALIAS afd_mesher)
target_include_directories(afd_mesher PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(afd_mesher PRIVATE nanoflann::nanoflann nlohmann_json::nlohmann_json)
target_compile_features(afd_mesher PUBLIC cxx_std_17)
set_target_properties(afd_mesher PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME mesher)
afd_set_warnings(afd_mesher)

add_executable(afdmesh cli/main.cpp)
target_link_libraries(afdmesh PRIVATE afd::mesher CLI11::CLI11)
afd_set_warnings(afdmesh)

include(GNUInstallDirs)
install(TARGETS afd_mesher afdmesh EXPORT afdmeshTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/afd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
