# agent_platform: which OpenBLAS kernels the programs run (re-executing with OPENBLAS_CORETYPE, LC_BLAS_* variables,
# a run's recorded kernels) and their check against plain loops. Uses the learner's GEMM wrappers and loop kernels.
add_library(agent_platform STATIC blas_kernel.cpp blas_check.cpp)
target_include_directories(agent_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agent_platform PUBLIC agent_core PRIVATE project_warnings)
