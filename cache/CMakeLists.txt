# The turn cache: the file format, the read-only store, the precompute (no Beast).
find_package(Threads REQUIRED)
pageturn_add_library(cache
  SOURCES format.cpp lattice.cpp store.cpp precompute.cpp
  PUBLIC pageturn::models Threads::Threads)
target_compile_definitions(pageturn_cache PRIVATE PAGETURN_VERSION="${PROJECT_VERSION}")
