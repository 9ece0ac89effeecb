# Env benchmark client (driven by bench/env/run.sh).
find_package(CLI11 CONFIG REQUIRED)
add_executable(bridge_bench bridge_bench.cpp)
target_link_libraries(bridge_bench PRIVATE lc_common CLI11::CLI11 fmt::fmt project_warnings)
set_target_properties(bridge_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The same loop on SumoEnvironment in process: what the bridge socket adds.
if(TARGET bridge_env)
  add_executable(env_direct_bench env_direct_bench.cpp)
  target_compile_definitions(env_direct_bench PRIVATE LC_SUMO_NET_DIR="${SUMO_NET_DIR}")
  target_include_directories(env_direct_bench PRIVATE ${CMAKE_SOURCE_DIR}/traci_bridge)
  target_link_libraries(env_direct_bench PRIVATE bridge_env CLI11::CLI11 fmt::fmt project_warnings)
  set_target_properties(env_direct_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
