# Google Benchmark programs. pageturn_add_bench(NAME SOURCES... LIBS...)
function(pageturn_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark pageturn::warnings)
endfunction()

pageturn_add_bench(bench_geometric SOURCES bench_geometric.cpp LIBS pageturn::models)
pageturn_add_bench(bench_fem SOURCES bench_fem.cpp LIBS pageturn::models)
pageturn_add_bench(bench_springs SOURCES bench_springs.cpp LIBS pageturn::models)

# The server's load generator with its bare Beast echo baseline (not Google Benchmark).
add_executable(pageturn_load load.cpp)
target_compile_definitions(pageturn_load PRIVATE PAGETURN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(pageturn_load PRIVATE pageturn::server pageturn::warnings)
add_dependencies(pageturn_load pageturn)

# Turn-cache accuracy table (interpolated vs direct solve, memory per lattice).
add_executable(cache_accuracy cache_accuracy.cpp)
target_link_libraries(cache_accuracy PRIVATE pageturn::cli pageturn::warnings)

# A mass-spring model solved on a physics grid against the output grid itself.
add_executable(spring_resample_error spring_resample_error.cpp)
target_link_libraries(spring_resample_error PRIVATE pageturn::models pageturn::warnings)

# The strain of what the turn cache serves (interpolated, resampled), checked as
# the physical models check their own poses.
add_executable(served_strain served_strain.cpp)
target_link_libraries(served_strain PRIVATE pageturn::cache pageturn::warnings)

# How exact serving a similar page's table scaled is (cache/store.hpp).
add_executable(similarity similarity.cpp)
target_link_libraries(similarity PRIVATE pageturn::cache pageturn::warnings)

# Run time against error: every model on the same drags against fem-shell on a
# fine mesh (scripts/bench-report runs it and plots it).
add_executable(turn_error turn_error.cpp)
target_link_libraries(turn_error PRIVATE pageturn::cache pageturn::protocol pageturn::warnings)
