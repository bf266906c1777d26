find_package(orocos_kdl REQUIRED)

# IK: our numerical and analytical solvers and KDL's LMA on the same 7-DoF arm and targets.
add_executable(bench_ik bench_ik.cpp)
target_include_directories(bench_ik PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_ik PRIVATE veritas::sim benchmark::benchmark ${orocos_kdl_LIBRARIES})

# A short run in ctest proves the benchmark works; figures come from a full run (bench/README.md).
if(VERITAS_BUILD_TESTS)
  add_test(NAME bench_ik_runs COMMAND bench_ik --benchmark_min_time=0.01)
endif()
