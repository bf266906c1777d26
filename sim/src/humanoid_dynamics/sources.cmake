# The humanoid in ODE (seed §3.2.1, §3.2.4): bodies, joints, motors, inverse/forward dynamics.
target_sources(veritas_sim PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/humanoid_dynamics/humanoid_body.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/humanoid_dynamics/limb_weld.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/humanoid_dynamics/humanoid_motion.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/humanoid_dynamics/dynamics_trainer.cpp
)
