# Clients of sph-server: the C++ client library, sphctl and the Python package.
find_package(cppzmq REQUIRED)
find_package(CLI11 REQUIRED)
add_subdirectory(client)
add_subdirectory(sphctl)
