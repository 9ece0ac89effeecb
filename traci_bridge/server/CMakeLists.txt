# The bridge's socket server (library bridge_server) and the traci_bridge executable.
find_package(CLI11 CONFIG REQUIRED)

add_library(bridge_server STATIC request_handler.cpp bridge_server.cpp heartbeat.cpp)
target_include_directories(bridge_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bridge_server
  PUBLIC bridge_interface lc_common Boost::boost
  PRIVATE project_warnings spdlog::spdlog fmt::fmt Threads::Threads)

# The executable needs the SUMO environment (traci_bridge/env, target bridge_env).
if(TARGET bridge_env)
  add_executable(traci_bridge main.cpp)
  target_compile_definitions(traci_bridge PRIVATE LC_SUMO_NET_DIR="${SUMO_NET_DIR}")
  target_include_directories(traci_bridge PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(traci_bridge PRIVATE bridge_server bridge_env CLI11::CLI11 spdlog::spdlog project_warnings)
  set_target_properties(traci_bridge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
