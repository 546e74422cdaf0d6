# tests/models/<family>/test_<concept>.cpp mirrors models/<family>/<concept>.cpp.
pageturn_add_test(test_models_core
  SOURCES core/test_sheet.cpp core/test_pointer.cpp core/test_pose_check.cpp
          core/test_mesh.cpp core/test_lengths.cpp test_registry.cpp
  LIBS pageturn::models)
pageturn_add_test(test_resample
  SOURCES core/test_resample.cpp
  LIBS pageturn::models)
pageturn_add_test(test_geometric_models
  SOURCES geometric/test_invariants.cpp geometric/test_peel2d.cpp geometric/test_peel3d.cpp
          geometric/test_cylinder.cpp geometric/test_cone.cpp
  LIBS pageturn::models)
pageturn_add_test(test_elastica
  SOURCES solvers/test_elastica.cpp
  LIBS pageturn::models)
pageturn_add_test(test_sparse_solver
  SOURCES solvers/test_sparse_solver.cpp solvers/test_continuation.cpp
          solvers/test_newmark.cpp solvers/test_chart_newton.cpp
  LIBS pageturn::models)
pageturn_add_test(test_fem_element
  SOURCES shell/test_shape.cpp shell/test_element.cpp solvers/test_skyline.cpp
  LIBS pageturn::models)
pageturn_add_test(test_fem_shell
  SOURCES shell/test_fem_shell.cpp shell/test_references.cpp
  LIBS pageturn::models)
pageturn_add_test(test_spring_kernels
  SOURCES springs/test_kernels.cpp
  LIBS pageturn::models)
pageturn_add_test(test_spring_models
  SOURCES springs/test_spring_models.cpp
  LIBS pageturn::models)
