# The SQLite store: every Store method's semantics, migrations, batching and isolation. The test
# reaches the internal header storage/src/sqlite_store.hpp for the writer's counters and hooks,
# and SQLite itself to make databases of other schema versions.
find_package(SQLite3 REQUIRED)
add_executable(test_store store_test.cpp)
target_include_directories(test_store PRIVATE ${PROJECT_SOURCE_DIR}/storage/src)
target_link_libraries(test_store PRIVATE veritas::storage SQLite::SQLite3 GTest::gtest_main veritas_warnings)
gtest_discover_tests(test_store DISCOVERY_TIMEOUT 60)
