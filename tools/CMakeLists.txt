# Clients of sph-server: the C++ client library, sphctl and the Python package.
find_package(cppzmq REQUIRED)
add_subdirectory(client)
add_subdirectory(sphctl)
