# The command line: the flag parser and the subcommands as a library the tests
# link too, and the `pageturn` program.
pageturn_add_library(cli
  SOURCES args.cpp solve.cpp precompute.cpp serve.cpp
  PUBLIC pageturn::models pageturn::protocol pageturn::cache pageturn::server
  PRIVATE spdlog::spdlog)

# The one program, at the top of the build tree: build/release/pageturn.
add_executable(pageturn main.cpp)
set_target_properties(pageturn PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(pageturn PRIVATE PAGETURN_VERSION="${PROJECT_VERSION}")
target_link_libraries(pageturn PRIVATE pageturn::cli pageturn::warnings)
