# Code both sides of the bridge socket share: env data types, protocol codec, env client.
add_library(lc_common INTERFACE)
target_include_directories(lc_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
