add_library(pageturn_models
  error.cpp
  sheet.cpp
  mesh.cpp
  pointer.cpp
  model.cpp
  resample.cpp
  crease.cpp
  peel2d.cpp
  peel3d.cpp
  cylinder.cpp
  cone.cpp
  elastica.cpp
  spring_kernels.cpp
  dihedral_kernels.cpp
  sparse_solver.cpp
  spring_calibration.cpp
  spring_system.cpp
  spring_model.cpp
  spring_basic.cpp
  spring_bend.cpp
  spring_dihedral.cpp
  fem_shape.cpp
  fem_element.cpp
  fem_mesh.cpp
  fem_skyline.cpp
  fem_solver.cpp
  fem_shell.cpp
)
add_library(pageturn::models ALIAS pageturn_models)
target_include_directories(pageturn_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pageturn_models
  PUBLIC Eigen3::Eigen
  PRIVATE pageturn::warnings)
# CHOLMOD (SuiteSparse) for the sparse Cholesky of sparse_solver.cpp, with
# whatever BLAS/LAPACK the system selects (OpenBLAS from scripts/setup).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
target_include_directories(pageturn_models PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(pageturn_models PRIVATE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
# The cone's vertex loop vectorises only when sqrt need not set errno (nothing in
# models/ reads errno; results are the same).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(cone.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
