#!/usr/bin/env bash
# The figures of docs/performance.md in one run: the calibration kernel (shared/bench/naive_sph.cpp,
# when it is there) before and after our benchmarks, so that ratios come from the same minutes,
# with the load average at each end. Usage: bench/measure.sh [BUILD_DIR]  (default build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
naive_src=../shared/bench/naive_sph.cpp
naive=$build/bench/naive_sph
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}

run_naive() {
  [ -x "$naive" ] || return 0
  echo "== naive_sph 46 30 ($OMP_NUM_THREADS threads)"
  "$naive" 46 30
}

if [ -f "$naive_src" ] && [ ! -x "$naive" ]; then
  g++ -O3 -march=native -fopenmp -std=c++20 "$naive_src" -o "$naive"
fi
echo "== $(uptime)"
run_naive
echo "== core: full step, neighbour search, threads quiet and beside a busy core"
"$build/bench/sph_bench_core" --benchmark_filter='BM_FullStep/|BM_FullStepThreads' \
  --benchmark_min_time=2 2>/dev/null
run_naive
echo "== solvers on scenes/dam_break.json at 101k particles"
"$build/bench/solvers/sph_bench_solvers" --benchmark_min_time=3 2>/dev/null
run_naive
echo "== $(uptime)"
