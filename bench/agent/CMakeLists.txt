# PASAC-PIDLag gradient-step throughput and the memory of a full replay buffer (driven by run.sh).
add_executable(agent_update_bench agent_update_bench.cpp)
target_link_libraries(agent_update_bench PRIVATE agent_core project_warnings)
