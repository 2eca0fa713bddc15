# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# Example programs and inputs (added with the pipeline).

# The deal.II examples (adaptive remeshing with solver_bridge).
if(AFD_WITH_DEALII)
  # Their command lines are parsed by CLI11, as afdmesh's.
  find_package(CLI11 REQUIRED)
  add_subdirectory(lshape_adaptive)
  # deal.II's step-6 with remeshing (ParameterHandler, no CLI11: it also builds alone).
  add_subdirectory(step6_remesh)
  add_subdirectory(plate_hole)
  add_subdirectory(tunnel_excavation)
endif()
