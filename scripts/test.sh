#!/usr/bin/env bash
# The README's test command: installs what is missing, builds everything (release), runs the
# whole CTest suite, then builds the asan+ubsan preset and runs the core's unit tests under it.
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
