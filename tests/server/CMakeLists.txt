# The turn cache (tests/server/test_cache_store.cpp, test_precompute.cpp).
pageturn_add_test(test_cache_store
  SOURCES test_cache_store.cpp
  LIBS pageturn::cache)
pageturn_add_test(test_precompute
  SOURCES test_precompute.cpp
  LIBS pageturn::cache)
# test_precompute runs the real binary (killed mid-run, then resumed).
add_dependencies(test_precompute pageturn)
