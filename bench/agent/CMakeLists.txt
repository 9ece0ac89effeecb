# PASAC-PIDLag gradient-step throughput and the memory of a full replay buffer (driven by run.sh).
add_executable(agent_update_bench agent_update_bench.cpp)
target_link_libraries(agent_update_bench PRIVATE agent_core agent_platform project_warnings)
target_include_directories(agent_update_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)

# One update written out (weights, batch, noise, losses, gradients) for torch_step_check.py (tests/agent_torch).
find_package(CLI11 REQUIRED)
add_executable(agent_step_dump agent_step_dump.cpp)
target_link_libraries(agent_step_dump PRIVATE agent_core agent_platform CLI11::CLI11 nlohmann_json::nlohmann_json project_warnings)
