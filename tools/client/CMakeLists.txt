# sph_client: the C++ client side of the protocol (Lazy Pirate control client, subscribers),
# shared by sphctl, the integration tests and the benchmarks.
add_library(sph_client STATIC control_client.cpp)
target_include_directories(sph_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_client PUBLIC sph_protocol cppzmq PRIVATE sph_build_flags)
