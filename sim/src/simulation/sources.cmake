# The Simulation module (seed §2.2, §2.4, §1.5): cognition, the Motion Manager and the run.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/simulation/cognition.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/simulation/motion_manager.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/simulation/motion_timing.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/simulation/press_force.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/simulation/simulation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/simulation/study.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/simulation/dependency_tree.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/simulation/unintended_collisions.cpp
)
