# The grasp module (seed §3.3.3): primitives as triangles, mesh queries, hand configurations and the
# Grasp Module's search.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/grasp/shape_tessellation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/grasp/collision_mesh.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/grasp/hand_configuration.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/grasp/grasp_planner.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/grasp/scene_grasp.cpp
)
