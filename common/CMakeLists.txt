# Code both sides of the bridge socket share: env data types, protocol framing and JSON codec, env client,
# the per-step CSV.
add_library(lc_common STATIC frame.cpp json_codec.cpp step_reply_text.cpp env_client.cpp step_csv.cpp)
target_include_directories(lc_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lc_common
  PUBLIC nlohmann_json::nlohmann_json Boost::boost
  PRIVATE project_warnings fmt::fmt Threads::Threads)
