# agent: core/ is the learner (networks, PASAC, PIDLag, replay, checkpoints); platform/ the OpenBLAS kernel choice
# and check; app/ the train/eval/watch program (run/ its plumbing, driving/ where a policy drives); probe/ the
# analysis commands on recorded states.
foreach(part core platform app probe)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
