# Benchmark executables (driven by bench/run.sh).
foreach(part env agent checkpoint)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
