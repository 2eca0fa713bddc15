# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# afd_dealii_target(flavour): the imported INTERFACE target afd::dealii, what a target
# that includes deal.II headers needs from the deal.II found before (deal.II 9.4's
# configuration variables): its include directories (MPI's among them), its user
# definitions and its library of the given flavour (RELEASE: deal.ii, DEBUG:
# deal.ii.g, imported targets of deal.II's own target file, included here if it was
# not yet).
#
# deal.II 9.4 exports no target carrying these (deal_ii_setup_target puts them on each
# of the project's targets, the include directories privately), so afd::solver_bridge
# links this one. The build uses this file as it is, and it is installed beside the
# package config, which makes the same target for a consumer from the deal.II that
# consumer finds: the installed afd::solver_bridge then resolves its deal.II link.
# The flavour is the one the bridge was compiled against (deal.II's Debug and Release
# libraries are not to be mixed), hence an argument and not the consumer's build type.
function(afd_dealii_target flavour)
  if(TARGET afd::dealii)
    return()
  endif()
  if(NOT TARGET ${DEAL_II_TARGET_${flavour}})
    include(${DEAL_II_TARGET_CONFIG})
  endif()
  add_library(afd::dealii INTERFACE IMPORTED)
  set_target_properties(afd::dealii PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${DEAL_II_INCLUDE_DIRS}"
    INTERFACE_COMPILE_DEFINITIONS "${DEAL_II_USER_DEFINITIONS};${DEAL_II_USER_DEFINITIONS_${flavour}}"
    INTERFACE_LINK_LIBRARIES "${DEAL_II_TARGET_${flavour}}")
endfunction()

# afd_dealii_flavour(out): the deal.II library flavour deal_ii_setup_target picks for
# this build type: DEBUG for a Debug build when deal.II has a debug library, RELEASE
# otherwise.
function(afd_dealii_flavour out)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug" AND DEAL_II_BUILD_TYPE MATCHES "Debug")
    set(${out} DEBUG PARENT_SCOPE)
  else()
    set(${out} RELEASE PARENT_SCOPE)
  endif()
endfunction()
