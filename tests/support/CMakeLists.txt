# Test support: child processes (sumo, traci_bridge) on free ports.
add_library(test_support STATIC child_process.cpp)
target_include_directories(test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_support PRIVATE project_warnings)
