# The command line: the flags of serve, `pageturn solve` and scripts/precompute-demo
# run as the real binary.
pageturn_add_test(test_serve_args
  SOURCES test_serve_args.cpp
  LIBS pageturn::cli)
pageturn_add_test(test_solve
  SOURCES test_solve.cpp
  LIBS pageturn::cli nlohmann_json::nlohmann_json)
add_dependencies(test_solve pageturn)
# scripts/precompute-demo (what scripts/serve runs first) on a tiny grid.
add_test(NAME PrecomputeDemo.FirstStartOnly
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_precompute_demo.sh $<TARGET_FILE:pageturn>)
