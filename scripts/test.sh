#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything (release), runs the
# whole CTest suite, then builds the asan+ubsan preset and runs the core's unit tests under it,
# and the fuzz preset (clang, libFuzzer) and
# runs each fuzz target for a few seconds from its seed corpus.
# Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
jobs=$(nproc)

echo "== release build"
cmake --preset release
cmake --build --preset release -j"$jobs"

echo "== release tests"
# Serial: the integration tests measure step rates, and every test owns its ports anyway.
ctest --preset release --timeout 900

echo "== asan+ubsan build (core)"
cmake --preset asan
cmake --build --preset asan -j"$jobs"
echo "== asan+ubsan tests (core, without the slow dam-break run)"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset asan --label-exclude slow --timeout 900

echo "== fuzz build (libFuzzer targets only)"
cmake --preset fuzz
cmake --build --preset fuzz -j"$jobs"
echo "== fuzz tests (each target for SPH_FUZZ_SECONDS from its corpus, and its regressions)"
ctest --preset fuzz --timeout 900
