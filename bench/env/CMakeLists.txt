# Env benchmark client (driven by bench/env/run.sh).
find_package(CLI11 CONFIG REQUIRED)
add_executable(bridge_bench bridge_bench.cpp)
target_link_libraries(bridge_bench PRIVATE lc_common CLI11::CLI11 fmt::fmt project_warnings)
set_target_properties(bridge_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
