#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ with clang, ASan and UBSan, replays every saved
# regression input, then fuzzes job_spec_fuzzer for N seconds (default 60) on a copy of the seed
# corpus. Exits non-zero when a regression or the fuzzer crashes; a crash input is left in
# build-fuzz/crashes/ (move it to tests/fuzz/regressions/ with a note in tests/fuzz/README.md).
#   scripts/fuzz.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
jobs="${FUZZ_BUILD_JOBS:-2}"

sanitize="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer"
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="$sanitize" -DCMAKE_CXX_FLAGS="$sanitize" \
  -DVERITAS_BUILD_TESTS=OFF -DVERITAS_BUILD_BENCH=OFF -DVERITAS_FUZZ=ON
cmake --build build-fuzz --target job_spec_fuzzer -j"$jobs"
fuzzer=build-fuzz/bin/job_spec_fuzzer
[ -x "$fuzzer" ] || fuzzer="$(find build-fuzz -type f -name job_spec_fuzzer -perm -u+x | head -n 1)"

# Undefined behaviour stops the run like a crash; leaks are bugs too.
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export ASAN_OPTIONS="detect_leaks=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
limits=(-max_len=65536 -timeout=10 -rss_limit_mb=2048)

# 1. Every regression input must pass (running files, not fuzzing: each input once).
shopt -s nullglob
inputs=()
for f in tests/fuzz/regressions/*; do [ -f "$f" ] && inputs+=("$f"); done  # not .keep (hidden)
if [ "${#inputs[@]}" -gt 0 ]; then
  echo "fuzz.sh: replaying ${#inputs[@]} regression input(s)"
  "$fuzzer" "${limits[@]}" "${inputs[@]}"
fi

# 2. Fuzz on a copy of the seed corpus (the fuzzer adds what it finds to it).
work=build-fuzz/corpus
crashes=build-fuzz/crashes
rm -rf "$work"
mkdir -p "$work" "$crashes"
cp tests/fuzz/corpus/* "$work"/
echo "fuzz.sh: fuzzing job_spec_fuzzer for ${seconds}s"
"$fuzzer" "${limits[@]}" -max_total_time="$seconds" -dict=tests/fuzz/job_spec.dict \
  -artifact_prefix="$crashes/" -print_final_stats=1 "$work"
echo "fuzz.sh: no crash in ${seconds}s"
