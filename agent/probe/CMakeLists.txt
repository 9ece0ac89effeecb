# agent_probe: `agent probe` and `agent critics`, what a policy and a checkpoint's critics do on the states of an
# evaluation trace (on the program's driving/ and config, and the learner).
add_library(agent_probe STATIC policy_probe.cpp probe_command.cpp critic_reading.cpp)
target_include_directories(agent_probe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agent_probe PUBLIC agent_app PRIVATE project_warnings)
