# Per-solver step benchmarks on a ~100k-particle dam break.
add_executable(sph_bench_solvers solver_bench.cpp)
target_link_libraries(sph_bench_solvers PRIVATE sph_core sph_scene_io sph_bench_main sph_build_flags)
