# What a checkpoint with a full replay buffer costs the training loop (driven by bench/run.sh checkpoint).
add_executable(checkpoint_bench checkpoint_bench.cpp)
target_link_libraries(checkpoint_bench PRIVATE agent_core project_warnings)
target_include_directories(checkpoint_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
set_target_properties(checkpoint_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
