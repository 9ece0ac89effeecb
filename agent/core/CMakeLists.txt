# agent_core: the learner (networks, PASAC / PASAC-PIDLag / -Lag / -Penalty, Lagrange multipliers, replay, checkpoints).
find_library(OPENBLAS_LIBRARY NAMES openblas PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread /usr/lib/x86_64-linux-gnu)
if(NOT OPENBLAS_LIBRARY)
  message(FATAL_ERROR "OpenBLAS not found: install libopenblas-dev")
endif()

add_library(agent_core STATIC
  pasac_config.cpp
  pid_lagrangian.cpp
  lagrange_multiplier.cpp
  replay_buffer.cpp
  binary_io.cpp
  policy.cpp
  pasac_agent.cpp
  checkpoint.cpp
  driving_settings.cpp
  nn/float_kernels.cpp)
# sqrt without errno, so that Adam's loop vectorises (the loops there never take sqrt of a negative).
set_source_files_properties(nn/float_kernels.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_include_directories(agent_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(agent_core PUBLIC EIGEN_USE_BLAS EIGEN_DONT_PARALLELIZE EIGEN_MAX_ALIGN_BYTES=64)
target_link_libraries(agent_core PUBLIC Eigen3::Eigen ${OPENBLAS_LIBRARY} spdlog::spdlog PRIVATE project_warnings)
