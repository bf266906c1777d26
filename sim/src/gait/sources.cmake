# The Gait module (seed §3.3.2): the floor graph of voxels, A* with node dropping and a Catmull-Rom
# spline, the gait cycles' normative curves and timing, and the step progress of Eq. 45-48.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gait/avatar_capsule.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gait/floor_graph.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gait/gait_path.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gait/gait_cycle.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gait/gait_planner.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gait/walk_pose.cpp
)
