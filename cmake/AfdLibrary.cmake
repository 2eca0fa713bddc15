# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# afd_library(target export_name): what every afdmesh library shares once add_library has
# named its sources: the afd::<export_name> alias, its include/ folder as the public
# include path (installed to the include directory), C++17, position-independent code,
# the export name in afdmeshTargets and the project's warnings.
function(afd_library target export_name)
  add_library(afd::${export_name} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${export_name})
  afd_set_warnings(${target})
endfunction()
