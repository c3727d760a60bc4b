# Clients of sph-server: sphctl (the C++ client library is sph_client in schema/cpp) and the
# Python package.
add_subdirectory(sphctl)
