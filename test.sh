#!/usr/bin/env bash
# Installs what is missing, builds in Release, and runs every test (CONTRACT.md §1).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/deps.sh
veritas_ensure_deps
veritas_configure_and_build build -DVERITAS_BUILD_TESTS=ON -DVERITAS_BUILD_BENCH=ON
ctest --test-dir build --output-on-failure -j"$(nproc)"
