// Process start-up for every program of ours that runs OpenMP loops (the server, sph-headless,
// the dam-break tool, the benchmarks, the test programs). Not part of the core: it touches the
// process's environment and may re-execute it.
#pragma once

namespace sph::runtime {

// Call first thing in main(). Unless the user chose a wait policy (OMP_WAIT_POLICY or
// GOMP_SPINCOUNT is set), re-executes the program once with OMP_WAIT_POLICY=passive, so that
// OpenMP's idle workers sleep instead of spinning. libgomp reads these variables once, when
// it is loaded, before main() runs; setting them later changes nothing, hence the re-exec.
//
// Why passive (bench/core_bench.cpp, BM_FullStepContended): with another process holding one
// of two cores, spinning workers took the 100k step from 17 ms (1 thread) to 88 ms
// (2 threads); GOMP_SPINCOUNT=1e4 still cost 30%; passive waiting loses nothing there. Returns
// normally when it does not re-execute (or the exec fails: then the program runs as it is).
void prefer_passive_openmp(char** argv);

}  // namespace sph::runtime
