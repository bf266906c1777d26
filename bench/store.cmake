# The store: frames, events and claim/finish cycles written per second (bench/README-store.md).
add_executable(bench_store bench_store.cpp)
target_include_directories(bench_store PRIVATE ${PROJECT_SOURCE_DIR}/storage/src)
target_link_libraries(bench_store PRIVATE veritas::storage benchmark::benchmark veritas_warnings)
if(VERITAS_BUILD_TESTS)
  add_test(NAME bench_store_runs COMMAND bench_store --benchmark_min_time=0.01)
endif()
