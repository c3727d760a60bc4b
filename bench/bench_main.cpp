// main() of every benchmark program: the start-up every program of ours has (passive OpenMP
// waiting, sph/runtime/openmp_startup.h), then Google Benchmark.
#include <benchmark/benchmark.h>

#include "sph/runtime/openmp_startup.h"

int main(int argc, char** argv) {
  sph::runtime::prefer_passive_openmp(argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
