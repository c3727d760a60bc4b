# sph_runtime: process start-up shared by every program that runs the core's OpenMP loops.
add_library(sph_runtime STATIC openmp_startup.cpp)
target_include_directories(sph_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_runtime PRIVATE sph_build_flags)
