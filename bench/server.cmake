# The HTTP and WebSocket side of veritas-server (bench/README-server.md):
# - bare_http_server: a minimal Beast async server answering one fixed response, the baseline of
#   bench/http_compare.sh (wrk on GET /api/v1/jobs/{id}, ours against it);
# - bench_ws_fanout: N WebSocket stream clients on one running study (drops, identical sequences).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

add_executable(bare_http_server bare_http_server.cpp)
target_link_libraries(bare_http_server PRIVATE Boost::headers Threads::Threads veritas_warnings)

add_executable(bench_ws_fanout ws_fanout.cpp)
target_link_libraries(bench_ws_fanout PRIVATE veritas::api Boost::headers Threads::Threads nlohmann_json::nlohmann_json veritas_warnings)

if(VERITAS_BUILD_TESTS)
  # A few clients on a tiny study, on a server the program starts itself (temp data dir, port 0).
  add_test(NAME bench_ws_fanout_runs
           COMMAND bench_ws_fanout --clients 3 --short --server $<TARGET_FILE:veritas-server> --workers 1)
  set_tests_properties(bench_ws_fanout_runs PROPERTIES TIMEOUT 60)
  # veritas-server finds veritas-worker beside it.
  add_dependencies(bench_ws_fanout veritas-server veritas-worker)
endif()
