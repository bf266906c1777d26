#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (CONTRACT.md §1):
#  1. Release build with tests and benchmarks; ctest runs the unit tests, the integration tests
#     (the real veritas-server on loopback ports, over HTTP and WebSocket) and a short run of each
#     benchmark program;
#  2. the unit and integration tests again under AddressSanitizer and UndefinedBehaviorSanitizer;
#  3. the libFuzzer target of the job-spec parser and validator (clang): its saved regression
#     inputs, then a bounded fuzzing run (VERITAS_FUZZ_SECONDS, default 60).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/deps.sh
veritas_ensure_deps

veritas_configure_and_build build -DVERITAS_BUILD_TESTS=ON -DVERITAS_BUILD_BENCH=ON
ctest --test-dir build --output-on-failure -j"$(nproc)"

veritas_configure_and_build build-sanitize -DVERITAS_BUILD_TESTS=ON -DVERITAS_BUILD_BENCH=OFF -DVERITAS_SANITIZE=ON
# The examples run once per user model there (2 in the Release run): the sanitizers are ~4x slower.
VERITAS_EXAMPLES_REPETITIONS=1 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)"

scripts/fuzz.sh "${VERITAS_FUZZ_SECONDS:-60}"
