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

add_executable(pageturn main.cpp)
target_compile_definitions(pageturn PRIVATE PAGETURN_VERSION="${PROJECT_VERSION}")
target_link_libraries(pageturn PRIVATE pageturn::cli pageturn::warnings)
