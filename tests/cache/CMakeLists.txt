# The turn cache: the file format, the store, the precompute.
pageturn_add_test(test_cache_format
  SOURCES test_format.cpp
  LIBS pageturn::cache)
pageturn_add_test(test_cache_store
  SOURCES test_store.cpp
  LIBS pageturn::cache)
pageturn_add_test(test_precompute
  SOURCES test_precompute.cpp
  LIBS pageturn::cli)
# test_precompute runs the real binary (killed mid-run, then resumed).
add_dependencies(test_precompute pageturn)
