#!/usr/bin/env bash
# Installs what is missing, builds in Release and starts the product (CONTRACT.md §1).
# The HTTP server is not built yet: until it lands, this runs the simulator's bundled demo.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/deps.sh
veritas_ensure_deps
veritas_configure_and_build build -DVERITAS_BUILD_TESTS=OFF -DVERITAS_BUILD_BENCH=OFF
echo "veritas: the server is not part of this build yet; running 'veritas-sim demo' instead."
exec build/bin/veritas-sim demo "$@"
