# The command-line parts that do not need Beast, as a library the tests link too.
add_library(pageturn_cli
  cli.cpp
  solve.cpp
)
add_library(pageturn::cli ALIAS pageturn_cli)
target_include_directories(pageturn_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pageturn_cli
  PUBLIC pageturn::models pageturn::protocol
  PRIVATE pageturn::warnings)

# The turn cache: precompute and the read-only store (no Beast).
find_package(Threads REQUIRED)
add_library(pageturn_cache
  cache_store.cpp
  precompute.cpp
)
add_library(pageturn::cache ALIAS pageturn_cache)
target_include_directories(pageturn_cache PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(pageturn_cache PRIVATE PAGETURN_VERSION="${PROJECT_VERSION}")
target_link_libraries(pageturn_cache
  PUBLIC pageturn::cli Threads::Threads
  PRIVATE pageturn::warnings)

# The HTTP/WebSocket server (Beast stays inside these .cpp files).
add_library(pageturn_server
  http_session.cpp
  listener.cpp
  metrics.cpp
  pose_source.cpp
  serve.cpp
  server.cpp
  shared_state.cpp
  static_files.cpp
  websocket_session.cpp
)
add_library(pageturn::server ALIAS pageturn_server)
target_include_directories(pageturn_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pageturn_server
  PUBLIC pageturn::cache pageturn::cli pageturn::protocol Boost::headers Threads::Threads spdlog::spdlog
  PRIVATE pageturn::warnings)

add_executable(pageturn main.cpp)
target_compile_definitions(pageturn PRIVATE PAGETURN_VERSION="${PROJECT_VERSION}")
target_link_libraries(pageturn PRIVATE pageturn::cache pageturn::cli pageturn::server pageturn::warnings)
