# Example programs and inputs (added with the pipeline).

# The deal.II examples (adaptive remeshing with solver_bridge).
if(AFD_WITH_DEALII)
  add_subdirectory(lshape_adaptive)
  add_subdirectory(plate_hole)
  add_subdirectory(tunnel_excavation)
endif()
