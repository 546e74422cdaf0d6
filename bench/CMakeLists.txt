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
target_link_libraries(cache_accuracy PRIVATE pageturn::cache pageturn::warnings)

# Unit costs of a mass-spring step (gradient, assembly, factorization, solve) and
# the floor they put under the 100x100 targets (not Google Benchmark: one state).
add_executable(spring_step_costs spring_step_costs.cpp)
target_link_libraries(spring_step_costs PRIVATE pageturn::models pageturn::warnings)

# A two-grid preconditioner on the fine-grid static Newton matrix, against its
# factorization (a measurement of the direction the 100x100 targets need).
add_executable(spring_two_grid spring_two_grid.cpp)
target_link_libraries(spring_two_grid PRIVATE pageturn::models pageturn::warnings)
add_executable(spring_resample_error spring_resample_error.cpp)
target_link_libraries(spring_resample_error PRIVATE pageturn::models pageturn::warnings)
