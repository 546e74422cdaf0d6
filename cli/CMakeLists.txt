# The command line: the flag parser and the subcommands as a library the tests
# link too, and the `pageturn` program.
add_library(pageturn_cli
  args.cpp
  solve.cpp
  precompute.cpp
  serve.cpp
)
add_library(pageturn::cli ALIAS pageturn_cli)
target_include_directories(pageturn_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pageturn_cli
  PUBLIC pageturn::models pageturn::protocol pageturn::cache pageturn::server
  PRIVATE pageturn::warnings spdlog::spdlog)

# The one program, at the top of the build tree: build/release/pageturn.
add_executable(pageturn main.cpp)
set_target_properties(pageturn PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(pageturn PRIVATE PAGETURN_VERSION="${PROJECT_VERSION}")
target_link_libraries(pageturn PRIVATE pageturn::cli pageturn::warnings)
