# The documents the HTTP server answers with (api/server_documents.cmake): run results stored and
# rebuilt, motion time series and BVH, input limits, results CSV, comparisons, the OpenAPI document.
add_executable(test_server_documents
  run_result_document_test.cpp
  motion_series_test.cpp
  json_limits_test.cpp
  openapi_test.cpp
  results_csv_test.cpp
  compare_document_test.cpp
)
target_link_libraries(test_server_documents PRIVATE veritas::api GTest::gtest_main veritas_warnings)
target_compile_definitions(test_server_documents PRIVATE VERITAS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
gtest_discover_tests(test_server_documents DISCOVERY_TIMEOUT 60)
