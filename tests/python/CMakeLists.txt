# The python/ package (lane_change_gym) under Debian's python3 with numpy: its pure parts and what it
# declares to Gymnasium (label python) and, over a real traci_bridge and real SUMO started by each test
# (labels sumo;python), the env, Gymnasium's env contract, the safety variant, the vector env, its
# autoreset modes and the example script.
set(LC_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy that runs the python/ package tests")
foreach(suite spaces gym_compat)
  add_test(NAME python_${suite} COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py)
  set_tests_properties(python_${suite} PROPERTIES LABELS "python" TIMEOUT 60
                       ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python")
endforeach()
if(TARGET traci_bridge)
  foreach(suite env gym_contract safe_env vector_env vector_autoreset example)
    add_test(NAME python_${suite}
             COMMAND ${LC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py --build-dir ${CMAKE_BINARY_DIR})
    set_tests_properties(python_${suite} PROPERTIES LABELS "sumo;python" TIMEOUT 120
                         ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python")
  endforeach()
endif()
