include(GoogleTest)
function(veritas_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE veritas::sim GTest::gtest_main veritas_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

veritas_unit_test(test_skeleton skeleton_test.cpp)
veritas_unit_test(test_forward_kinematics forward_kinematics_test.cpp)
