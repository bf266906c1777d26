find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(assimp REQUIRED)

# The server's parts as a library, so the tests can link them without main().
add_library(veritas_server_core STATIC
  src/options.cpp src/logger.cpp src/crypto.cpp src/metrics.cpp src/http_common.cpp src/router.cpp
  src/stream_hub.cpp src/websocket_session.cpp src/stored_study.cpp src/asset_files.cpp src/dispatcher.cpp
  src/app.cpp src/routes.cpp src/routes_catalog.cpp src/routes_ops.cpp src/routes_jobs.cpp src/routes_runs.cpp
  src/routes_assets.cpp src/routes_senses.cpp src/http_session.cpp)
target_include_directories(veritas_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(veritas_server_core PUBLIC veritas::api veritas::storage veritas_worker_pool Boost::headers
                      Threads::Threads OpenSSL::Crypto assimp::assimp PRIVATE veritas_warnings)
# Beast and Asio compiled once here, not in every file that includes them.
target_compile_definitions(veritas_server_core PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED)
veritas_precompile_common(veritas_server_core <boost/asio/ip/tcp.hpp> <boost/asio/strand.hpp> <boost/beast/core.hpp>
                          <boost/beast/http.hpp> <boost/beast/websocket.hpp> <nlohmann/json.hpp>)

add_executable(veritas-server src/main.cpp)
target_link_libraries(veritas-server PRIVATE veritas_server_core veritas_warnings)
add_dependencies(veritas-server veritas-worker)
