# Error estimators on plain per-cell arrays: no deal.II here (only solver_bridge links
# it). Eigen is used inside the sources only, hence a build-time dependency.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(afd_error_estimators
  src/cell_mesh.cpp
  src/recovery_estimator.cpp
  src/size_from_error.cpp
)
add_library(afd::error_estimators ALIAS afd_error_estimators)
target_include_directories(afd_error_estimators PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# afd::mesher for Point, Mesh, DensityPoint, errors and the exact orient2d.
target_link_libraries(afd_error_estimators
  PUBLIC afd::mesher
  PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen>)
target_compile_features(afd_error_estimators PUBLIC cxx_std_17)
set_target_properties(afd_error_estimators PROPERTIES POSITION_INDEPENDENT_CODE ON
  EXPORT_NAME error_estimators)
afd_set_warnings(afd_error_estimators)

include(GNUInstallDirs)
install(TARGETS afd_error_estimators EXPORT afdmeshTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/afd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
