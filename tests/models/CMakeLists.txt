pageturn_add_test(test_models_core
  SOURCES test_sheet.cpp test_pointer.cpp test_mesh.cpp test_model_factory.cpp
  LIBS pageturn::models)
pageturn_add_test(test_geometric_models
  SOURCES test_geometric_invariants.cpp test_peel2d.cpp test_peel3d.cpp test_cylinder.cpp test_cone.cpp
  LIBS pageturn::models)
pageturn_add_test(test_elastica
  SOURCES test_elastica.cpp
  LIBS pageturn::models)
pageturn_add_test(test_fem_element
  SOURCES test_fem_shape.cpp test_fem_element.cpp test_fem_skyline.cpp
  LIBS pageturn::models)
pageturn_add_test(test_fem_shell
  SOURCES test_fem_shell.cpp test_fem_references.cpp
  LIBS pageturn::models)
pageturn_add_test(test_sparse_solver
  SOURCES test_sparse_solver.cpp
  LIBS pageturn::models)
pageturn_add_test(test_spring_kernels
  SOURCES test_spring_kernels.cpp
  LIBS pageturn::models)
pageturn_add_test(test_spring_models
  SOURCES test_spring_models.cpp
  LIBS pageturn::models)
pageturn_add_test(test_resample
  SOURCES test_resample.cpp
  LIBS pageturn::models)
# Not a ctest: the stability sweep at 5x5 ... 100x100 takes minutes (README, issue 5).
add_executable(spring_stability_sweep spring_stability_sweep.cpp)
target_link_libraries(spring_stability_sweep PRIVATE pageturn::models pageturn::warnings)
add_executable(spring_cantilever_table spring_cantilever_table.cpp)
target_link_libraries(spring_cantilever_table PRIVATE pageturn::models pageturn::warnings)
