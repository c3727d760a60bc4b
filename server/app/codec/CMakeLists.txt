# sph_server_codec: the server's adapters between the SPH core's types (Params, ParamDecl,
# StepStats, ParticleState, sph::Error) and the wire, on top of sph_protocol. Only the server
# (and its benchmarks and codec tests) links it; clients never see a core type.
add_library(sph_server_codec STATIC
  error_codec.cpp
  event_codec.cpp
  frame_codec.cpp
  param_codec.cpp
  stats_codec.cpp
)
target_include_directories(sph_server_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_server_codec PUBLIC sph_protocol sph_core PRIVATE sph_build_flags)
