# Unit tests of the protocol codec (no sockets, no server). Label "protocol".
add_executable(sph_protocol_tests codec_test.cpp)
target_link_libraries(sph_protocol_tests PRIVATE sph_protocol GTest::gtest_main sph_build_flags)
gtest_discover_tests(sph_protocol_tests PROPERTIES LABELS protocol DISCOVERY_TIMEOUT 30)
