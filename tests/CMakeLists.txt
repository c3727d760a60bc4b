find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(core)
foreach(dir integration viewer physics)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
