# traci_bridge: env/ turns SUMO (over libtraci) into an RL environment; server/ serves it on a socket.
add_library(bridge_interface INTERFACE)
target_include_directories(bridge_interface INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bridge_interface INTERFACE lc_common)
foreach(part env server)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
