# The network: the HTTP/WebSocket server (Beast stays inside these .cpp files).
find_package(Threads REQUIRED)
add_library(pageturn_server
  http_session.cpp
  listener.cpp
  metrics.cpp
  pose_source.cpp
  server.cpp
  shared_state.cpp
  static_files.cpp
  websocket_session.cpp
)
add_library(pageturn::server ALIAS pageturn_server)
target_include_directories(pageturn_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pageturn_server
  PUBLIC pageturn::cache pageturn::protocol Boost::headers Threads::Threads spdlog::spdlog
  PRIVATE pageturn::warnings)
