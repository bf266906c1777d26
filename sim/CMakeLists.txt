# veritas::sim — the simulator: no network, no database.
add_library(veritas_sim
  src/math/rotation.cpp
  src/humanoid/skeleton.cpp
  src/humanoid/build_skeleton.cpp
  src/humanoid/configuration.cpp
  src/humanoid/forward_kinematics.cpp
  src/motion/motion_interpolation.cpp
  src/motion/configuration_distance.cpp
  src/ik/ik_chain.cpp
  src/ik/numerical_ik.cpp
  src/ik/analytical_ik.cpp
  src/ik/ik_manager.cpp
)
add_library(veritas::sim ALIAS veritas_sim)
target_include_directories(veritas_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(veritas_sim PUBLIC Eigen3::Eigen PRIVATE veritas_warnings)
