# Safe lane change with hybrid-action SAC (PASAC, PASAC-PIDLag) over SUMO.
# Components: common (protocol + env client), traci_bridge (SUMO <-> RL env server),
# agent (learner, trainer, evaluator), rollout (env inspection tool), tests, bench.
cmake_minimum_required(VERSION 3.22)
project(safe_lane_change LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings for project targets (third-party headers are included as SYSTEM).
add_library(project_warnings INTERFACE)
target_compile_options(project_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(GTest REQUIRED)

# The TraCI C++ client from Debian's sumo package.
find_path(LIBTRACI_INCLUDE_DIR libsumo/libtraci.h PATHS /usr/include /usr/share/sumo/include)
find_library(LIBTRACI_LIBRARY NAMES tracicpp libtracicpp PATHS /usr/lib /usr/lib/x86_64-linux-gnu /usr/share/sumo/bin)
if(NOT LIBTRACI_INCLUDE_DIR OR NOT LIBTRACI_LIBRARY)
  message(FATAL_ERROR "libtraci (libtracicpp) not found: run launch_scripts/install_deps.sh")
endif()
add_library(libtraci::libtraci UNKNOWN IMPORTED)
set_target_properties(libtraci::libtraci PROPERTIES
  IMPORTED_LOCATION "${LIBTRACI_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${LIBTRACI_INCLUDE_DIR}")

enable_testing()
# Absolute paths handed to tests and tools.
set(SUMO_NET_DIR "${CMAKE_SOURCE_DIR}/sumo_net")

add_subdirectory(common)
add_subdirectory(traci_bridge)
if(EXISTS ${CMAKE_SOURCE_DIR}/rollout/CMakeLists.txt)
  add_subdirectory(rollout)
endif()
add_subdirectory(agent)
add_subdirectory(tests)
add_subdirectory(bench)
if(EXISTS ${CMAKE_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
