# veritas-sim — the simulator on the command line (CONTRACT §1); uses api and sim only.
add_executable(veritas-sim main.cpp skeleton_command.cpp demo_command.cpp job_file.cpp run_command.cpp validate_command.cpp examples_command.cpp
               compare_command.cpp)
target_link_libraries(veritas-sim PRIVATE veritas::api veritas::sim veritas::render veritas_warnings)
veritas_precompile_common(veritas-sim <nlohmann/json.hpp>)
