# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Error estimators on plain per-cell arrays: no deal.II here (only solver_bridge links
# it). Eigen is header-only and used inside the sources only (no public header includes
# it); as this is a static library it still appears in the exported link interface
# ($<LINK_ONLY:Eigen3::Eigen>), so the package config finds it, as it finds the mesher's.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(afd_error_estimators
  src/cell_mesh.cpp
  src/recovery_estimator.cpp
  src/size_from_error.cpp
)
afd_library(afd_error_estimators error_estimators)
# afd::mesher for Point, Mesh, DensityPoint, errors and the exact orient2d.
target_link_libraries(afd_error_estimators
  PUBLIC afd::mesher
  PRIVATE Eigen3::Eigen)

include(GNUInstallDirs)
install(TARGETS afd_error_estimators EXPORT afdmeshTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/afd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
