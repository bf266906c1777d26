# libFuzzer targets (clang only). Used from the top-level project with -DVERITAS_FUZZ=ON (see
# scripts/fuzz.sh, which also compiles the whole build with -fsanitize=fuzzer-no-link,address,undefined
# so that the libraries under test are instrumented), or standalone:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined
cmake_minimum_required(VERSION 3.22)
if(NOT TARGET veritas::api)
  # Standalone: the simulator and the api library from the repository, nothing else.
  project(veritas_fuzz LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  get_filename_component(VERITAS_FUZZ_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
  set(PROJECT_SOURCE_DIR "${VERITAS_FUZZ_ROOT}")
  if(NOT TARGET veritas_warnings)
    add_library(veritas_warnings INTERFACE)
  endif()
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3.10 REQUIRED)
  add_subdirectory("${VERITAS_FUZZ_ROOT}/sim" "${CMAKE_CURRENT_BINARY_DIR}/sim")
  add_subdirectory("${VERITAS_FUZZ_ROOT}/api" "${CMAKE_CURRENT_BINARY_DIR}/api")
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh does)")
endif()

add_executable(job_spec_fuzzer job_spec_fuzzer.cpp)
target_link_libraries(job_spec_fuzzer PRIVATE veritas::api veritas_warnings)
target_compile_options(job_spec_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(job_spec_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
set_target_properties(job_spec_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
