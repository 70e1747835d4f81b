# Live status (RUN/live/status.json) and the terminal dashboard of `pyrobed monitor`.
find_package(nlohmann_json 3 CONFIG REQUIRED)

add_library(pyrobed_monitor
  live_status.cpp
  dashboard.cpp
  chain.cpp)
add_library(pyrobed::monitor ALIAS pyrobed_monitor)
target_include_directories(pyrobed_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# nlohmann is public: live_status.hpp declares to_json/from_json (json_fwd.hpp).
target_link_libraries(pyrobed_monitor PUBLIC pyrobed::base nlohmann_json::nlohmann_json
  PRIVATE pyrobed_warnings)
