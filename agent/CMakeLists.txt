# agent: core/ is the learner (networks, PASAC, PIDLag, replay, checkpoints); app/ the train/eval program.
foreach(part core app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
