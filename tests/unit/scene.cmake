# Scene module tests (seed §4).
veritas_unit_test(test_scene_objects scene_objects_test.cpp)
veritas_unit_test(test_scene_dof_chain scene_dof_chain_test.cpp)
veritas_unit_test(test_scene_rules scene_rules_test.cpp)
veritas_unit_test(test_scene_validation scene_validation_test.cpp)
