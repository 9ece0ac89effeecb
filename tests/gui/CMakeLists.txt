# sumo-gui under Xvfb: the bridge's GUI view, and launch_scripts/watch.sh following a training run.
# ctest labels: gui, sumo (they need Debian's xvfb and sumo-gui).
find_package(ZLIB REQUIRED)
add_executable(gui_view_tests gui_view_test.cpp png_image.cpp xvfb_display.cpp)
target_include_directories(gui_view_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gui_view_tests PRIVATE bridge_env test_support ZLIB::ZLIB GTest::gtest_main project_warnings)
target_compile_definitions(gui_view_tests PRIVATE LC_SUMO_NET_DIR="${SUMO_NET_DIR}")
gtest_discover_tests(gui_view_tests PROPERTIES LABELS "gui;sumo" ENVIRONMENT SUMO_HOME=/usr/share/sumo)
# A tiny training run, then launch_scripts/watch.sh under Xvfb: it loads the run's policy, then the newer one a
# resumed run saves.
add_test(NAME watch_picks_up_newer_policy COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/watch_picks_up_policy.sh ${CMAKE_BINARY_DIR})
set_tests_properties(watch_picks_up_newer_policy PROPERTIES LABELS "gui;sumo" TIMEOUT 180)
