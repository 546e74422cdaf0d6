# The network: the HTTP/WebSocket server (Beast stays inside these .cpp files).
find_package(Threads REQUIRED)
pageturn_add_library(server
  SOURCES http_session.cpp listener.cpp metrics.cpp on_demand.cpp origins.cpp pose_source.cpp server.cpp
          shared_state.cpp static_files.cpp websocket_session.cpp
  PUBLIC pageturn::cache pageturn::protocol Boost::headers Threads::Threads spdlog::spdlog
  PRIVATE ZLIB::ZLIB)
