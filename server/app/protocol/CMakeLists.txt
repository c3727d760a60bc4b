# sph_protocol: the codec between the core's types and the wire schema. No sockets, so unit
# tests and benchmarks drive it directly.
add_library(sph_protocol STATIC
  event_codec.cpp
  frame_codec.cpp
  param_codec.cpp
  reply_codec.cpp
  request_codec.cpp
  stats_codec.cpp
  wire_error.cpp
)
target_include_directories(sph_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_protocol PUBLIC sph_wire sph_core PRIVATE sph_build_flags)
