# rollout: the environment inspection tool (scripted controllers over a bridge, per-step CSV).
find_package(CLI11 CONFIG REQUIRED)

add_library(rollout_lib STATIC controller.cpp episode_summary.cpp)
target_include_directories(rollout_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rollout_lib PUBLIC lc_common PRIVATE fmt::fmt project_warnings)

add_executable(rollout main.cpp)
target_link_libraries(rollout PRIVATE rollout_lib lc_common CLI11::CLI11 fmt::fmt project_warnings)
set_target_properties(rollout PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
