# Fuzzing of the bridge protocol (fuzz/README.md).
# - libFuzzer targets bridge_request and client_reply: built with clang by a sub-build of fuzz/libfuzzer
#   (ExternalProject, target fuzz_targets, not part of `all`: the ctest fixture fuzz_build or
#   bench/run.sh fuzz builds it), when clang++ and libFuzzer are found.
# - bridge_socket_fuzz: random, truncated, oversized and mutated frames against a real traci_bridge over
#   a real SUMO (this gcc build).

# The socket fuzz needs the real bridge and the test support code (child processes, free ports).
if(TARGET traci_bridge AND TARGET test_support)
  add_executable(bridge_socket_fuzz socket_fuzz.cpp socket_fuzz_frames.cpp)
  target_compile_definitions(bridge_socket_fuzz PRIVATE LC_SUMO_NET_DIR="${SUMO_NET_DIR}"
    LC_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  target_include_directories(bridge_socket_fuzz PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  target_link_libraries(bridge_socket_fuzz PRIVATE lc_common test_support Threads::Threads project_warnings)
  set_target_properties(bridge_socket_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  add_dependencies(bridge_socket_fuzz traci_bridge)
  add_test(NAME fuzz_socket_sumo COMMAND bridge_socket_fuzz --seconds 30 --seed 1)
  set_tests_properties(fuzz_socket_sumo PROPERTIES LABELS "fault;sumo" TIMEOUT 120)
endif()

# The libFuzzer sub-build: clang++ that links -fsanitize=fuzzer,address,undefined.
set(LC_FUZZ_BINARY_DIR "${CMAKE_BINARY_DIR}/fuzz-clang" CACHE PATH "build directory of the libFuzzer targets")
find_program(LC_CLANGXX NAMES clang++ clang++-14)
if(LC_CLANGXX AND NOT DEFINED LC_FUZZ_LIBFUZZER_LINKS)
  set(probe_dir "${CMAKE_BINARY_DIR}/fuzz-probe")
  file(WRITE "${probe_dir}/probe.cpp"
    "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${LC_CLANGXX} -fsanitize=fuzzer,address,undefined probe.cpp -o probe
    WORKING_DIRECTORY "${probe_dir}" RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(LC_FUZZ_LIBFUZZER_LINKS TRUE CACHE BOOL "clang++ links -fsanitize=fuzzer,address,undefined")
  endif()
endif()
if(NOT LC_FUZZ_LIBFUZZER_LINKS)
  message(STATUS "fuzz: clang++ with libFuzzer not found (install clang libclang-rt-14-dev): no libFuzzer targets, no fuzz tests")
  return()
endif()
message(STATUS "fuzz: libFuzzer targets with ${LC_CLANGXX} in ${LC_FUZZ_BINARY_DIR} (target fuzz_targets)")

include(ExternalProject)
set(fuzz_generator_args -G "${CMAKE_GENERATOR}")
ExternalProject_Add(fuzz_targets
  SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/libfuzzer"
  BINARY_DIR "${LC_FUZZ_BINARY_DIR}"
  CMAKE_ARGS -DCMAKE_CXX_COMPILER=${LC_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
  CMAKE_GENERATOR "${CMAKE_GENERATOR}"
  INSTALL_COMMAND ""
  BUILD_ALWAYS TRUE
  EXCLUDE_FROM_ALL TRUE
  USES_TERMINAL_BUILD TRUE)

# ctest: build once (fixture), then a few seconds of each target.
add_test(NAME fuzz_build COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target fuzz_targets)
set_tests_properties(fuzz_build PROPERTIES LABELS "fault;fuzz" FIXTURES_SETUP fuzz_binaries TIMEOUT 1200)
foreach(target bridge_request client_reply)
  add_test(NAME fuzz_${target}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh --bin-dir ${LC_FUZZ_BINARY_DIR} --target ${target} --seconds 5
      --work ${CMAKE_BINARY_DIR}/fuzz-work/ctest_${target})
  set_tests_properties(fuzz_${target} PROPERTIES LABELS "fault;fuzz" FIXTURES_REQUIRED fuzz_binaries TIMEOUT 120)
endforeach()
