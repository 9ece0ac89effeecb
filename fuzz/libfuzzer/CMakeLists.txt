# The libFuzzer targets, built with clang (-fsanitize=fuzzer,address,undefined) as a project of their own:
# configured by fuzz/CMakeLists.txt (ExternalProject) or directly:
#   cmake -S fuzz/libfuzzer -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ && cmake --build build-fuzz
# Compiles just the protocol sources the targets need (no libtraci, no OpenBLAS).
cmake_minimum_required(VERSION 3.22)
project(lc_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()

find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

get_filename_component(lc_root "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(fuzz_dir "${lc_root}/fuzz")
set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# The protocol code under test, instrumented for coverage (fuzzer-no-link) and the sanitizers.
add_library(fuzz_protocol STATIC
  ${lc_root}/common/frame.cpp ${lc_root}/common/json_codec.cpp ${lc_root}/common/step_reply_text.cpp
  ${lc_root}/common/env_client.cpp ${lc_root}/traci_bridge/server/request_handler.cpp)
target_include_directories(fuzz_protocol PUBLIC ${lc_root}/common ${lc_root}/traci_bridge
  ${lc_root}/traci_bridge/server ${fuzz_dir})
target_compile_options(fuzz_protocol PUBLIC ${sanitizers} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(fuzz_protocol PUBLIC ${sanitizers})
target_link_libraries(fuzz_protocol PUBLIC nlohmann_json::nlohmann_json fmt::fmt-header-only Boost::boost
  Threads::Threads)

foreach(target bridge_request client_reply)
  add_executable(${target}_fuzzer ${fuzz_dir}/${target}_fuzzer.cpp)
  target_compile_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target}_fuzzer PRIVATE fuzz_protocol)
endforeach()

# The seed corpus writer (reuses the instrumented protocol code rather than compiling it twice).
add_executable(make_seeds ${fuzz_dir}/make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE fuzz_protocol)
