# The turn cache: the file format, the read-only store, the precompute (no Beast).
find_package(Threads REQUIRED)
add_library(pageturn_cache
  format.cpp
  lattice.cpp
  store.cpp
  precompute.cpp
)
add_library(pageturn::cache ALIAS pageturn_cache)
target_include_directories(pageturn_cache PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(pageturn_cache PRIVATE PAGETURN_VERSION="${PROJECT_VERSION}")
target_link_libraries(pageturn_cache
  PUBLIC pageturn::models Threads::Threads
  PRIVATE pageturn::warnings)
