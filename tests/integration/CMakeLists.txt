# Integration tests: the real veritas-server on an ephemeral loopback port with a fresh data dir,
# talked to over real HTTP and WebSocket by the clients in server_fixture.cpp.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

add_library(veritas_itest_fixture STATIC server_fixture.cpp)
target_link_libraries(veritas_itest_fixture PUBLIC Boost::headers Threads::Threads nlohmann_json::nlohmann_json GTest::gtest PRIVATE veritas_warnings)
target_compile_definitions(veritas_itest_fixture PRIVATE
  VERITAS_SERVER_EXE="$<TARGET_FILE:veritas-server>" VERITAS_SIM_EXE="$<TARGET_FILE:veritas-sim>"
  VERITAS_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

function(veritas_integration_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE veritas_itest_fixture GTest::gtest_main veritas_warnings)
  target_compile_definitions(${name} PRIVATE VERITAS_SERVER_EXE="$<TARGET_FILE:veritas-server>"
                             VERITAS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data" VERITAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} veritas-server veritas-worker veritas-sim)
  # One process per suite (each starts its own server): ctest runs suites side by side.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS integration)
endfunction()

veritas_integration_test(test_server_jobs server_jobs_test.cpp)
veritas_integration_test(test_server_requests server_requests_test.cpp)
veritas_integration_test(test_server_resilience server_resilience_test.cpp)
veritas_integration_test(test_server_openapi server_openapi_test.cpp)
