# Protocol benchmarks at 100k particles: frame size and encode time, publish->receive latency
# with 1 and 4 subscribers, step rate with 0 and 4 subscribers.
find_package(benchmark REQUIRED)
if(NOT TARGET sph_server)
  return()
endif()
add_executable(sph_bench_protocol protocol_bench.cpp)
target_link_libraries(sph_bench_protocol PRIVATE sph_server sph_client sph_bench_main
                      sph_build_flags)
