# The humanoid in ODE (seed §3.2.1, §3.2.4): level-2 dynamics of the avatar.
veritas_unit_test(test_humanoid_body humanoid_body_test.cpp)
veritas_unit_test(test_humanoid_dynamics humanoid_dynamics_test.cpp)
veritas_unit_test(test_dynamics_trainer dynamics_trainer_test.cpp)
