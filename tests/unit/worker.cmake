# The simulation worker process and the pool that supervises it, with the real veritas-worker.
add_executable(test_worker_pool worker_pool_test.cpp)
target_link_libraries(test_worker_pool PRIVATE veritas_worker_pool veritas::api GTest::gtest_main veritas_warnings)
target_compile_definitions(test_worker_pool PRIVATE VERITAS_WORKER_EXE="$<TARGET_FILE:veritas-worker>"
                           VERITAS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(test_worker_pool veritas-worker)
gtest_discover_tests(test_worker_pool DISCOVERY_TIMEOUT 60)
