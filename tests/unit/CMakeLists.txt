# Unit tests. Few executables (each link and each test discovery costs build time, above all under
# the sanitizers): the simulator and the documents in test_unit, the bundled examples (long runs)
# in test_examples, the store, and the worker pool with the real veritas-worker. ctest still runs
# every test in its own process (gtest_discover_tests), so one test's crash fails only itself.
include(GoogleTest)

add_executable(test_unit
  # the simulator (seed §2-§6)
  skeleton_test.cpp forward_kinematics_test.cpp rotation_test.cpp motion_interpolation_test.cpp
  ik_chain_test.cpp numerical_ik_test.cpp analytical_ik_test.cpp ik_manager_test.cpp
  physics_world_test.cpp scene_objects_test.cpp scene_dof_chain_test.cpp scene_rules_test.cpp
  scene_validation_test.cpp humanoid_body_test.cpp humanoid_dynamics_test.cpp resting_fingers_test.cpp resting_limbs_test.cpp dynamics_trainer_test.cpp
  collision_test.cpp world_determinism_test.cpp avatar_mesh_test.cpp task_manager_test.cpp
  high_level_actions_test.cpp metrics_test.cpp newton_euler_test.cpp simulation_test.cpp grasp_run_test.cpp ergonomics_test.cpp ergonomics_originals_test.cpp
  motion_manager_test.cpp motion_planner_test.cpp reach_planning_test.cpp planned_pose_test.cpp planned_retry_test.cpp prm_roadmap_store_test.cpp ompl_harness_test.cpp gait_test.cpp grasp_planner_test.cpp walk_run_test.cpp
  planning_validity_test.cpp walk_level2_test.cpp press_force_test.cpp
  heap_counter.cpp
  # the documents (CONTRACT §4, §5) and what the server answers with
  skeleton_document_test.cpp documents_test.cpp job_document_test.cpp scenario_document_test.cpp
  user_model_test.cpp population_test.cpp run_result_document_test.cpp motion_series_test.cpp json_limits_test.cpp
  openapi_test.cpp results_csv_test.cpp compare_document_test.cpp run_gltf_test.cpp
  exclusion_document_test.cpp assertion_test.cpp
  # the senses (seed §3.4.2, §3.5)
  vision_filter_test.cpp look_at_test.cpp hearing_filter_test.cpp scene_sound_test.cpp eye_view_test.cpp eye_frames_test.cpp visibility_run_test.cpp sound_run_test.cpp
  # the server's stream hub relayed from the store (issue 15): its two sources, not the whole server
  stream_hub_relay_test.cpp ${PROJECT_SOURCE_DIR}/server/src/stream_hub.cpp ${PROJECT_SOURCE_DIR}/server/src/logger.cpp)
# The avatar-mesh tests write skinned meshes with assimp's exporter, so the test links assimp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(UNIT_TEST_ASSIMP REQUIRED IMPORTED_TARGET assimp)
target_link_libraries(test_unit PRIVATE veritas::api veritas::sim veritas::render PkgConfig::UNIT_TEST_ASSIMP GTest::gtest_main veritas_warnings)
# The vision tests draw and encode images themselves.
target_link_libraries(test_unit PRIVATE opencv_imgproc opencv_imgcodecs)
target_compile_definitions(test_unit PRIVATE VERITAS_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/api/schemas"
                           VERITAS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
veritas_precompile_common(test_unit <ode/ode.h> <nlohmann/json.hpp> <gtest/gtest.h>)
gtest_discover_tests(test_unit DISCOVERY_TIMEOUT 60)

# The bundled examples (examples/*.json, seed §6.2): each is parsed and run, and the verdicts of the
# seed's two experiments are checked against what the simulation gives. Each example runs once per
# process (the results are shared by the tests); VERITAS_EXAMPLES_REPETITIONS (default 2) sets the
# repetitions, e.g. 1 under the sanitizers.
add_executable(test_examples examples_test.cpp strength_test.cpp)
target_link_libraries(test_examples PRIVATE veritas::api GTest::gtest_main veritas_warnings)
veritas_precompile_common(test_examples <nlohmann/json.hpp> <gtest/gtest.h>)
# The Examples tests share their runs within a process, so they run as one ctest test (one process:
# each example is simulated once, not once per test; under the sanitizers 84 s instead of 316 s of
# CPU). The Strength tests run their own jobs, each in its own process.
add_test(NAME Examples COMMAND test_examples --gtest_filter=Examples.*)
set_tests_properties(Examples PROPERTIES TIMEOUT 900)
gtest_discover_tests(test_examples TEST_FILTER "Strength.*" DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900)

# The store: every Store method's semantics on SQLite and on PostgreSQL, and what only one of
# them has (migrations, batching, isolation; reconnection, concurrent claims). The test reaches the
# internal header storage/src/sqlite_store.hpp for the writer's counters and hooks, SQLite itself to
# make databases of other schema versions, and libpq to make a database per PostgreSQL case.
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_STORE_LIBPQ REQUIRED IMPORTED_TARGET libpq)
set(VERITAS_TEST_PG_DIR "${CMAKE_BINARY_DIR}/pg-test")
add_executable(test_store store_test.cpp)
target_include_directories(test_store PRIVATE ${PROJECT_SOURCE_DIR}/storage/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_store PRIVATE veritas::storage SQLite::SQLite3 PkgConfig::TEST_STORE_LIBPQ GTest::gtest_main
                      veritas_warnings)
target_compile_definitions(test_store PRIVATE VERITAS_TEST_PG_URI_FILE="${VERITAS_TEST_PG_DIR}/uri"
                           VERITAS_PG_TEST_SERVER_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/pg_test_server.sh")
gtest_discover_tests(test_store TEST_FILTER "-*Postgres*" DISCOVERY_TIMEOUT 60)
# The PostgreSQL cases share one throwaway server (scripts/pg_test_server.sh): ctest starts it
# before the first of them and stops and removes it after the last. Without PostgreSQL's binaries
# the start fails with a message saying what to install, and the cases fail rather than skip.
add_test(NAME store_pg_server_start COMMAND ${PROJECT_SOURCE_DIR}/scripts/pg_test_server.sh start ${VERITAS_TEST_PG_DIR})
add_test(NAME store_pg_server_stop COMMAND ${PROJECT_SOURCE_DIR}/scripts/pg_test_server.sh stop ${VERITAS_TEST_PG_DIR})
set_tests_properties(store_pg_server_start PROPERTIES FIXTURES_SETUP veritas_pg TIMEOUT 120)
set_tests_properties(store_pg_server_stop PROPERTIES FIXTURES_CLEANUP veritas_pg TIMEOUT 120)
gtest_discover_tests(test_store TEST_FILTER "*Postgres*" DISCOVERY_TIMEOUT 60
                     PROPERTIES FIXTURES_REQUIRED veritas_pg)
# Where PostgreSQL is missing, the start says what to install (and exits non-zero).
add_test(NAME store_pg_server_names_the_missing_package
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/pg_test_server.sh start ${CMAKE_CURRENT_BINARY_DIR}/pg-missing)
set_tests_properties(store_pg_server_names_the_missing_package PROPERTIES ENVIRONMENT "VERITAS_PG_BIN=/nonexistent"
                     PASS_REGULAR_EXPRESSION "not installed; install the Debian package 'postgresql'")

# The simulation worker process and the pool that supervises it, with the real veritas-worker.
add_executable(test_worker_pool worker_pool_test.cpp)
target_link_libraries(test_worker_pool PRIVATE veritas_worker_pool veritas::api GTest::gtest_main veritas_warnings)
target_compile_definitions(test_worker_pool PRIVATE VERITAS_WORKER_EXE="$<TARGET_FILE:veritas-worker>"
                           VERITAS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(test_worker_pool veritas-worker)
veritas_precompile_common(test_worker_pool <nlohmann/json.hpp> <gtest/gtest.h>)
gtest_discover_tests(test_worker_pool DISCOVERY_TIMEOUT 60)

# The command line (CONTRACT §1): documents print, bad options and bad jobs exit non-zero.
add_test(NAME cli_skeleton_prints_the_skeleton_document COMMAND veritas-sim skeleton --json --sex female --height-m 1.62 --mass-kg 58)
set_tests_properties(cli_skeleton_prints_the_skeleton_document PROPERTIES
  PASS_REGULAR_EXPRESSION "\"height_m\": 1.62.*\"RootBone\".*\"RightIndexFingertip\".*\"LowerTorso_joint\"")
add_test(NAME cli_skeleton_rejects_unknown_sex COMMAND veritas-sim skeleton --sex other)
set_tests_properties(cli_skeleton_rejects_unknown_sex PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_skeleton_rejects_an_impossible_height COMMAND veritas-sim skeleton --height-m 7)
set_tests_properties(cli_skeleton_rejects_an_impossible_height PROPERTIES PASS_REGULAR_EXPRESSION "/anthropometry/height_m: must be a number within")
add_test(NAME cli_demo_reaches_with_both_methods COMMAND veritas-sim demo)
set_tests_properties(cli_demo_reaches_with_both_methods PROPERTIES
  PASS_REGULAR_EXPRESSION "right_arm_index: reached.*right_body_index: reached.*right_arm \\(analytical\\): reached.*within the range of motion: yes")

set(VERITAS_TEST_DATA "${PROJECT_SOURCE_DIR}/tests/data")
add_test(NAME cli_validate_prints_every_error_with_its_pointer COMMAND veritas-sim validate ${VERITAS_TEST_DATA}/bad-job.json)
set_tests_properties(cli_validate_prints_every_error_with_its_pointer PROPERTIES
  PASS_REGULAR_EXPRESSION "5 errors.*/scene/objects/2/mass_kg.*/user_models/3: unknown preset \"astronaut\".*/params/planner")
add_test(NAME cli_validate_exits_2_on_a_bad_job COMMAND veritas-sim validate ${VERITAS_TEST_DATA}/bad-job.json)
set_tests_properties(cli_validate_exits_2_on_a_bad_job PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_validate_json_is_the_problem_document COMMAND veritas-sim validate --json ${VERITAS_TEST_DATA}/bad-job.json)
set_tests_properties(cli_validate_json_is_the_problem_document PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_run_prints_the_summary_table COMMAND veritas-sim run ${VERITAS_TEST_DATA}/drawer-job.json)
set_tests_properties(cli_run_prints_the_summary_table PROPERTIES
  PASS_REGULAR_EXPRESSION "elderly — 2 runs, success 100 %.*open-drawer/pull +success 100 %.*shoulder +[0-9.]+ ± [0-9.]+")
add_test(NAME cli_run_json_prints_the_results_summary COMMAND veritas-sim run ${VERITAS_TEST_DATA}/drawer-job.json --json)
set_tests_properties(cli_run_json_prints_the_results_summary PROPERTIES
  PASS_REGULAR_EXPRESSION "\"user_models\": \\[.*\"body_locations\".*\"rom_torque_comfort\"")
add_test(NAME cli_run_writes_results_and_runs COMMAND veritas-sim run ${VERITAS_TEST_DATA}/drawer-job.json --out ${CMAKE_CURRENT_BINARY_DIR}/cli-run-out)
set_tests_properties(cli_run_writes_results_and_runs PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*results.json and 6 run documents")
add_test(NAME cli_run_prints_a_users_own_placement COMMAND veritas-sim run ${VERITAS_TEST_DATA}/moved-user-job.json)
set_tests_properties(cli_run_prints_a_users_own_placement PROPERTIES
  PASS_REGULAR_EXPRESSION "fully-capable — 1 runs, success 0 %.*rheumatoid-arthritis — 1 runs, success 100 %[^\n]*\n  own placement: root at \\(0\\.000, 0\\.000, [0-9.]+\\) m, heading 0 deg, fixed, standing \\(the job's: root at \\(-1\\.000, 0\\.000, ")
add_test(NAME cli_run_refuses_a_bad_job COMMAND veritas-sim run ${VERITAS_TEST_DATA}/bad-job.json)
set_tests_properties(cli_run_refuses_a_bad_job PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_run_refuses_a_missing_file COMMAND veritas-sim run ${VERITAS_TEST_DATA}/no-such-job.json)
set_tests_properties(cli_run_refuses_a_missing_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_run_failing_assertion_exits_1_and_its_junit_names_it
         COMMAND ${CMAKE_COMMAND} -DVERITAS_SIM=$<TARGET_FILE:veritas-sim> -DJOB=${VERITAS_TEST_DATA}/moved-user-job.json
                 -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli-assert-out -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_assert_check.cmake)
add_test(NAME cli_compare_of_two_summaries_prints_a_verdict
         COMMAND veritas-sim compare ${VERITAS_TEST_DATA}/compare-drawer-above.json ${VERITAS_TEST_DATA}/compare-drawer-below.json)
set_tests_properties(cli_compare_of_two_summaries_prints_a_verdict PROPERTIES PASS_REGULAR_EXPRESSION
  "elderly — runs: compare-drawer-above 10, compare-drawer-below 10.*shoulder +mean_torque_nm +14 ± 0.4 +9 ± 0.32 +-5 +\\[-5.[0-9]+, -4.[0-9]+\\] +better: compare-drawer-below.*elbow +mean_torque_nm .* no difference")
add_test(NAME cli_compare_json_is_the_api_document
         COMMAND veritas-sim compare --json ${VERITAS_TEST_DATA}/compare-drawer-above.json ${VERITAS_TEST_DATA}/compare-drawer-below.json)
set_tests_properties(cli_compare_json_is_the_api_document PROPERTIES PASS_REGULAR_EXPRESSION
  "\"name\": \"workplace-drawer-above\".*\"shoulder\": .*\"better\": \"compare-drawer-below\".*\"verdict\": \"better\"")
add_test(NAME cli_compare_refuses_a_missing_file COMMAND veritas-sim compare ${VERITAS_TEST_DATA}/compare-drawer-above.json ${VERITAS_TEST_DATA}/no-such-summary.json)
set_tests_properties(cli_compare_refuses_a_missing_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_compare_names_the_missing_file COMMAND veritas-sim compare ${VERITAS_TEST_DATA}/compare-drawer-above.json ${VERITAS_TEST_DATA}/no-such-summary.json)
set_tests_properties(cli_compare_names_the_missing_file PROPERTIES PASS_REGULAR_EXPRESSION "no-such-summary.json: no such file")
add_test(NAME cli_compare_refuses_a_job_spec COMMAND veritas-sim compare ${VERITAS_TEST_DATA}/compare-drawer-above.json ${VERITAS_TEST_DATA}/drawer-job.json)
set_tests_properties(cli_compare_refuses_a_job_spec PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_compare_says_a_job_spec_is_no_summary COMMAND veritas-sim compare ${VERITAS_TEST_DATA}/compare-drawer-above.json ${VERITAS_TEST_DATA}/drawer-job.json)
set_tests_properties(cli_compare_says_a_job_spec_is_no_summary PROPERTIES PASS_REGULAR_EXPRESSION "drawer-job.json: a job spec, not a results summary")
add_test(NAME cli_compare_refuses_a_file_that_is_not_json COMMAND veritas-sim compare ${VERITAS_TEST_DATA}/compare-drawer-above.json ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
set_tests_properties(cli_compare_refuses_a_file_that_is_not_json PROPERTIES PASS_REGULAR_EXPRESSION "CMakeLists.txt: not valid JSON")
