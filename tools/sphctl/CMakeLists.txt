find_package(nlohmann_json 3.10 REQUIRED)
add_executable(sphctl main.cpp commands.cpp reply_json.cpp)
target_link_libraries(sphctl PRIVATE sph_client sph_runtime CLI11::CLI11 nlohmann_json::nlohmann_json
                      sph_build_flags)

# sph-keygen: CURVE key pairs as ZeroMQ certificate files (docs/security.md).
add_executable(sph-keygen keygen_main.cpp)
target_link_libraries(sph-keygen PRIVATE sph_curve sph_runtime CLI11::CLI11 sph_build_flags)
