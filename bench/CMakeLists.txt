find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

# Core: full step and neighbour search on lattice blocks at spacing h/2.
add_executable(sph_bench_core core_bench.cpp)
target_link_libraries(sph_bench_core PRIVATE sph_core sph_runtime Threads::Threads benchmark::benchmark sph_build_flags)

foreach(dir protocol solvers)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
