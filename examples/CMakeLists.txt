# Example programs and inputs (added with the pipeline).

# The deal.II examples (adaptive remeshing with solver_bridge).
if(AFD_WITH_DEALII)
  # Their command lines are parsed by CLI11, as afdmesh's.
  find_package(CLI11 REQUIRED)
  add_subdirectory(lshape_adaptive)
  add_subdirectory(plate_hole)
  add_subdirectory(tunnel_excavation)
endif()
