# bridge_env: the lane-change environment over SUMO (libtraci), plus its pure logic (no TraCI).
add_library(bridge_env_logic STATIC
  reward.cpp
  ttc.cpp
  observation.cpp
  episode_layout.cpp
  episode_rules.cpp
  actuator.cpp
  reset_validation.cpp)
target_include_directories(bridge_env_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bridge_env_logic PUBLIC bridge_interface PRIVATE project_warnings)

add_library(bridge_env STATIC
  sumo_environment.cpp
  gui_view.cpp
  traci_connection.cpp
  traci_reader.cpp)
target_include_directories(bridge_env PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bridge_env PUBLIC bridge_interface bridge_env_logic libtraci::libtraci spdlog::spdlog
  PRIVATE project_warnings)
