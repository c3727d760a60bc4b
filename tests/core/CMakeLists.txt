# Unit tests of the SPH core: physics invariants, the grid, parameters, scenes, determinism.
add_executable(sph_core_tests
  kernel_test.cpp
  neighbor_grid_test.cpp
  params_test.cpp
  scene_test.cpp
  physics_test.cpp
  determinism_test.cpp
  checkpoint_test.cpp
  recording_file_test.cpp
  obstacle_motion_test.cpp
  emitter_test.cpp
  probe_test.cpp
  device_backend_test.cpp
  verlet_lists_test.cpp
)
target_link_libraries(sph_core_tests PRIVATE sph_core sph_scene_io sph_test_main sph_build_flags)
target_compile_definitions(sph_core_tests PRIVATE SPH_TEST_SCENE_DIR="${SPH_SCENE_DIR}")
target_include_directories(sph_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# Each test is its own CTest entry; the long dam-break run gets a label of its own so the
# sanitizer build can skip it.
gtest_discover_tests(sph_core_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)

add_executable(sph_core_slow_tests dam_break_test.cpp)
target_link_libraries(sph_core_slow_tests PRIVATE sph_core sph_scene_io sph_test_main sph_build_flags)
target_compile_definitions(sph_core_slow_tests PRIVATE SPH_TEST_SCENE_DIR="${SPH_SCENE_DIR}")
target_include_directories(sph_core_slow_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
gtest_discover_tests(sph_core_slow_tests PROPERTIES LABELS slow TIMEOUT 600 DISCOVERY_TIMEOUT 60)

add_test(NAME docs_params_table
  COMMAND ${CMAKE_COMMAND} -DHEADLESS=$<TARGET_FILE:sph-headless> -DREADME=${PROJECT_SOURCE_DIR}/docs/parameters.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_params.cmake)
set_tests_properties(docs_params_table PROPERTIES LABELS core)

# Snapshot files and their writer thread (server/scene_io), read back with HDF5's C API.
find_package(HDF5 REQUIRED COMPONENTS C)
add_executable(sph_snapshot_tests snapshot_test.cpp)
target_link_libraries(sph_snapshot_tests PRIVATE sph_snapshots sph_scene_io HDF5::HDF5 sph_test_main
                      sph_build_flags)
target_compile_definitions(sph_snapshot_tests PRIVATE SPH_TEST_SCENE_DIR="${SPH_SCENE_DIR}")
target_include_directories(sph_snapshot_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
gtest_discover_tests(sph_snapshot_tests PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)
