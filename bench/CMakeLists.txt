find_package(orocos_kdl REQUIRED)

# IK: our numerical and analytical solvers and KDL's LMA on the same 7-DoF arm and targets.
add_executable(bench_ik bench_ik.cpp)
target_include_directories(bench_ik PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_ik PRIVATE veritas::sim benchmark::benchmark ${orocos_kdl_LIBRARIES})

# A short run in ctest proves the benchmark works; figures come from a full run (bench/README.md).
if(VERITAS_BUILD_TESTS)
  add_test(NAME bench_ik_runs COMMAND bench_ik --benchmark_min_time=0.01)
endif()

# Dynamics: one level-2 step of the full avatar (ours, ODE QuickStep) against MuJoCo on a model
# generated from the same skeleton (bench/humanoid.xml).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(MUJOCO QUIET mujoco)
endif()
if(MUJOCO_FOUND)
  set(MUJOCO_LIBS ${MUJOCO_LINK_LIBRARIES})
  set(MUJOCO_INCLUDES ${MUJOCO_INCLUDE_DIRS})
else()
  find_library(MUJOCO_LIB mujoco REQUIRED)
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  set(MUJOCO_LIBS ${MUJOCO_LIB})
  set(MUJOCO_INCLUDES ${MUJOCO_INCLUDE_DIR})
endif()
add_executable(bench_dynamics bench_dynamics.cpp)
target_include_directories(bench_dynamics PRIVATE ${MUJOCO_INCLUDES})
target_link_libraries(bench_dynamics PRIVATE veritas::sim benchmark::benchmark ${MUJOCO_LIBS})
# The generated MJCF is written there at run time (bench/humanoid.xml is a copy of it).
target_compile_definitions(bench_dynamics PRIVATE VERITAS_BENCH_OUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")

if(VERITAS_BUILD_TESTS)
  add_test(NAME bench_dynamics_runs COMMAND bench_dynamics --benchmark_min_time=0.01)
endif()

# The whole automotive study (seed §6.2.1, the bundled examples) at levels 1 and 2 on one thread.
add_executable(bench_study bench_study.cpp)
target_link_libraries(bench_study PRIVATE veritas::api veritas::sim benchmark::benchmark)
if(VERITAS_BUILD_TESTS)
  add_test(NAME bench_study_runs COMMAND bench_study --study_repetitions=1)
endif()
# Motion planning (issue 11): RRT-Connect, RRT and PRM on the unit tests' arm-and-box problem; the
# floor graph and A* (bench_gait.cpp); the grasp search for the unit tests' handle (bench_grasp.cpp).
add_executable(bench_planning bench_planning.cpp bench_gait.cpp bench_grasp.cpp bench_reach_scenes.cpp)
target_include_directories(bench_planning PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
target_link_libraries(bench_planning PRIVATE veritas::api veritas::sim benchmark::benchmark)
if(VERITAS_BUILD_TESTS)
  # RRT's and PRM's fixed 20 seeds take about a minute: the short run takes RRT-Connect and the
  # kept-roadmap PRM query only (the unit tests plan with every planner), the gait cases and one grasp search,
  # after one run per planner of OMPL's harness on the examples' reaches (1 s limit each).
  add_test(NAME bench_planning_runs COMMAND bench_planning --benchmark_min_time=0.01
           --ompl-harness=${CMAKE_CURRENT_BINARY_DIR}/bench_planning_harness --ompl-harness-runs=1 --ompl-harness-time=1
           "--benchmark_filter=BM_Query/rrt_connect|BM_PrmReusedRoadmapQuery|Gait|FloorGraph|BM_GraspSearch/power_only")
endif()

include(store.cmake)   # frames and runs written per second into the SQLite store
include(server.cmake)  # bare Beast server for the wrk comparison, WebSocket fan-out

# The senses (issue 12): the vision filters at 640x480 against a bare cv::transform, the hearing
# filter on a 10 s clip, and the two-eye render of the automotive example (its job through the API).
add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE veritas::api veritas::render benchmark::benchmark)
if(VERITAS_BUILD_TESTS)
  add_test(NAME bench_vision_runs COMMAND bench_vision --benchmark_min_time=0.01)
endif()
