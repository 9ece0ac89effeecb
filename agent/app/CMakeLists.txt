# The agent program: train, eval, watch, export, probe (on agent_core and the bridge client in lc_common); driving/ is
# where a policy drives (mask, act, shields, interventions, cost, resets) for all of them.
find_package(toml11 REQUIRED)
find_package(CLI11 REQUIRED)
add_library(agent_app STATIC train_config.cpp run_files.cpp eval_metrics.cpp stop_signal.cpp bridge_link.cpp checkpoint_writer.cpp
            trainer.cpp evaluator.cpp watcher.cpp policy_probe.cpp probe_command.cpp
            driving/driver.cpp driving/reset_params.cpp)
target_include_directories(agent_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agent_app PUBLIC agent_core lc_common toml11::toml11 spdlog::spdlog Threads::Threads
                      PRIVATE project_warnings)
add_executable(agent main.cpp)
target_link_libraries(agent PRIVATE agent_app CLI11::CLI11 project_warnings)
set_target_properties(agent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
