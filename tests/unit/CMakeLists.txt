include(GoogleTest)
function(veritas_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE veritas::sim GTest::gtest_main veritas_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

veritas_unit_test(test_skeleton skeleton_test.cpp)
veritas_unit_test(test_forward_kinematics forward_kinematics_test.cpp)
veritas_unit_test(test_numerical_ik numerical_ik_test.cpp)
veritas_unit_test(test_analytical_ik analytical_ik_test.cpp)
veritas_unit_test(test_rotation rotation_test.cpp)
veritas_unit_test(test_motion_interpolation motion_interpolation_test.cpp)
veritas_unit_test(test_ik_chain ik_chain_test.cpp)

add_executable(test_skeleton_document skeleton_document_test.cpp)
target_link_libraries(test_skeleton_document PRIVATE veritas::api GTest::gtest_main veritas_warnings)
gtest_discover_tests(test_skeleton_document DISCOVERY_TIMEOUT 60)

# The command line: the skeleton document parses as JSON; bad options exit non-zero.
add_test(NAME cli_skeleton_prints_the_skeleton_document COMMAND veritas-sim skeleton --json --sex female --height-m 1.62 --mass-kg 58)
set_tests_properties(cli_skeleton_prints_the_skeleton_document PROPERTIES
  PASS_REGULAR_EXPRESSION "\"height_m\": 1.62.*\"RootBone\".*\"RightIndexFingertip\".*\"LowerTorso_joint\"")
add_test(NAME cli_skeleton_rejects_unknown_sex COMMAND veritas-sim skeleton --sex other)
set_tests_properties(cli_skeleton_rejects_unknown_sex PROPERTIES WILL_FAIL TRUE)
veritas_unit_test(test_ik_manager ik_manager_test.cpp)
add_test(NAME cli_skeleton_rejects_an_impossible_height COMMAND veritas-sim skeleton --height-m 7)
set_tests_properties(cli_skeleton_rejects_an_impossible_height PROPERTIES PASS_REGULAR_EXPRESSION "/anthropometry/height_m: must be a number within")
add_test(NAME cli_demo_reaches_with_both_methods COMMAND veritas-sim demo)
set_tests_properties(cli_demo_reaches_with_both_methods PROPERTIES
  PASS_REGULAR_EXPRESSION "right_arm_index: reached.*right_body_index: reached.*right_arm \\(analytical\\): reached.*within the range of motion: yes")
veritas_unit_test(test_physics_world physics_world_test.cpp)
include(scene.cmake)
include(humanoid_dynamics.cmake)
