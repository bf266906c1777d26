# veritas-worker: one simulation at a time in its own process (docs/workers.md), and the
# WorkerPool the server supervises it with.
find_package(Threads REQUIRED)

add_executable(veritas-worker worker/worker_main.cpp worker/run_executor.cpp)
target_link_libraries(veritas-worker PRIVATE veritas::api veritas::sim veritas::render veritas_warnings)
veritas_precompile_common(veritas-worker <nlohmann/json.hpp>)

add_library(veritas_worker_pool STATIC src/worker_pool.cpp)
# src/ for worker_pool.hpp; the server folder for worker/protocol.hpp, shared with the worker.
target_include_directories(veritas_worker_pool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(veritas_worker_pool PUBLIC Threads::Threads PRIVATE nlohmann_json::nlohmann_json veritas_warnings)
