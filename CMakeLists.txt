cmake_minimum_required(VERSION 3.25)
project(sph VERSION 0.1.0 LANGUAGES C CXX)

option(SPH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SPH_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SPH_BUILD_SERVER "Build sph-server, sphctl and the wire protocol (needs ZeroMQ, FlatBuffers)" ON)
option(SPH_BUILD_VIEWER "Build sph-viewer (needs GLFW, GLM, glad, Dear ImGui)" ON)
option(SPH_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
set(SPH_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_program(SPH_CCACHE ccache)
if(SPH_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${SPH_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SPH_CCACHE})
endif()

# Debian's python3-* packages import under /usr/bin/python3; a python3 earlier on PATH may be
# another interpreter without them.
set(SPH_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter with Debian's python3-* packages")

# Flags every target of ours gets; definitions and options go on targets, never directory-wide.
add_library(sph_build_flags INTERFACE)
target_compile_options(sph_build_flags INTERFACE -Wall -Wextra -Wpedantic)
if(SPH_NATIVE)
  target_compile_options(sph_build_flags INTERFACE -march=native)
endif()
if(SPH_SANITIZE)
  target_compile_options(sph_build_flags INTERFACE -fsanitize=${SPH_SANITIZE} -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=all)
  target_link_options(sph_build_flags INTERFACE -fsanitize=${SPH_SANITIZE})
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.10 REQUIRED)

set(SPH_SCENE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(SPH_SHADER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders)

# Before any add_subdirectory, so that every folder can register its tests.
if(SPH_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(server/core)
find_package(CLI11 REQUIRED)
add_subdirectory(server/runtime)
add_subdirectory(server/scene_io)
add_subdirectory(server/demo)
# The dam-break validation tool needs only the core (and CLI11, header-only).
add_subdirectory(tools/dam_break)

if(SPH_BUILD_SERVER)
  foreach(dir schema server/app tools)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endif()

if(SPH_BUILD_VIEWER AND SPH_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/CMakeLists.txt)
  add_subdirectory(viewer)
endif()

if(SPH_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(SPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
