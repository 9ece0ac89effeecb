# The agent program: train, eval, watch, export, print-config, kernels (on agent_core, agent_platform and the bridge
# client in lc_common), and probe / critics from agent_probe. run/ is the plumbing of a run (config, bridge links,
# run files, background checkpoint writer, stop signal); driving/ is where a policy drives (mask, act, shields,
# interventions, cost, resets) for all of them.
find_package(toml11 REQUIRED)
find_package(CLI11 REQUIRED)
add_library(agent_app STATIC run/train_config.cpp run/run_files.cpp run/stop_signal.cpp run/bridge_link.cpp
            run/checkpoint_writer.cpp eval_metrics.cpp trainer.cpp evaluator.cpp watcher.cpp
            driving/driver.cpp driving/reset_params.cpp)
target_include_directories(agent_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agent_app PUBLIC agent_core lc_common toml11::toml11 spdlog::spdlog
                      Threads::Threads PRIVATE agent_platform project_warnings)
add_executable(agent main.cpp)
target_link_libraries(agent PRIVATE agent_app agent_probe agent_platform CLI11::CLI11 project_warnings)
set_target_properties(agent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
