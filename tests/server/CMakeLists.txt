# Server tests: unit tests of the Beast-free parts, and integration tests over
# loopback with a Beast WebSocket client (tests/server/client.*) against the
# server in-process and the real `pageturn serve`.
add_library(pageturn_test_client STATIC client.cpp)
target_link_libraries(pageturn_test_client PUBLIC pageturn::server PRIVATE pageturn::warnings ZLIB::ZLIB)
target_compile_definitions(pageturn_test_client PRIVATE
  PAGETURN_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PAGETURN_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}")

pageturn_add_test(test_server_static_files
  SOURCES test_static_files.cpp
  LIBS pageturn_test_client pageturn::server)
pageturn_add_test(test_server_origins
  SOURCES test_origins.cpp
  LIBS pageturn::server)
pageturn_add_test(test_server_metrics
  SOURCES test_metrics.cpp
  LIBS pageturn::server)

pageturn_add_test(test_server_serve
  SOURCES test_serve.cpp
  LIBS pageturn_test_client pageturn::server nlohmann_json::nlohmann_json)
# The tests run the real binary (serve, and solve for the reference geometry).
add_dependencies(test_server_serve pageturn)

# The independent peer: the npm package `ws` against the real server.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME server_ws_peer
    COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/ws_peer.test.mjs)
  set_tests_properties(server_ws_peer PROPERTIES
    ENVIRONMENT "PAGETURN_SOURCE_DIR=${PROJECT_SOURCE_DIR};PAGETURN_BINARY_DIR=${PROJECT_BINARY_DIR}"
    TIMEOUT 60)
endif()

# The HTTP side over loopback: origins (CORS, preflight, the /ws upgrade), ETag,
# gzip; and serve --allow-origin as the real binary.
pageturn_add_test(test_server_http_session
  SOURCES test_http_session.cpp
  LIBS pageturn_test_client pageturn::server)
add_dependencies(test_server_http_session pageturn)

# The turn cache served end to end by the in-process server.
pageturn_add_test(test_serve_cache
  SOURCES test_serve_cache.cpp
  LIBS pageturn_test_client pageturn::server pageturn::cache)

pageturn_add_test(test_on_demand
  SOURCES test_on_demand.cpp
  LIBS pageturn_test_client pageturn::server pageturn::cache)
