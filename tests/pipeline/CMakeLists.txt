# The whole three-process pipeline through the launch scripts, with a tiny budget (label sumo).
add_test(NAME pipeline_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_smoke.sh ${CMAKE_BINARY_DIR})
set_tests_properties(pipeline_smoke PROPERTIES LABELS "sumo;pipeline" TIMEOUT 300)
