# Tests: unit tests of pure logic, SUMO tests (label "sumo", start their own SUMO), pipeline tests.
include(GoogleTest)
foreach(part support env bridge protocol agent app pipeline fault python agent_torch gui slurm sweep plots)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
