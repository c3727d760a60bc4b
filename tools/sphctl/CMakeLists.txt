find_package(nlohmann_json 3.10 REQUIRED)
add_executable(sphctl main.cpp commands.cpp reply_json.cpp)
target_link_libraries(sphctl PRIVATE sph_client sph_runtime CLI11::CLI11 nlohmann_json::nlohmann_json
                      sph_build_flags)
