# Tests: unit tests of pure logic, SUMO tests (label "sumo", start their own SUMO), pipeline tests.
include(GoogleTest)
# Every test target sees tests/support/ (temp_dir.hpp: the temporary folders a test removes when it ends).
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/support)
foreach(part support env bridge protocol agent app pipeline fault python agent_torch gui slurm sweep plots)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
