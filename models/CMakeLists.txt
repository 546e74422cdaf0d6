# The page models, one library: models/core (sheet, grid, pose, pointer, the
# model interface), the families geometric/, springs/, shell/, the numerical
# solvers/, and registry.cpp above them all (models/registry.hpp).
pageturn_add_library(models SOURCES
  core/error.cpp
  core/sheet.cpp
  core/mesh.cpp
  core/pointer.cpp
  core/pose_check.cpp
  core/model.cpp
  core/resample.cpp
  core/lengths.cpp
  geometric/crease.cpp
  geometric/peel2d.cpp
  geometric/peel3d.cpp
  geometric/cylinder.cpp
  geometric/cone.cpp
  solvers/elastica.cpp
  solvers/sparse_solver.cpp
  solvers/skyline.cpp
  solvers/steppers.cpp
  solvers/newton.cpp
  solvers/chart_newton.cpp
  springs/kernels.cpp
  springs/dihedral_kernels.cpp
  springs/calibration.cpp
  springs/system.cpp
  springs/spring_model.cpp
  springs/static_solver.cpp
  springs/newton.cpp
  springs/integrators.cpp
  springs/basic.cpp
  springs/bend.cpp
  springs/dihedral.cpp
  shell/shape.cpp
  shell/element.cpp
  shell/mesh.cpp
  shell/shell_solver.cpp
  shell/fem_shell.cpp
  registry.cpp
  PUBLIC Eigen3::Eigen)
# CHOLMOD (SuiteSparse) for the sparse Cholesky of solvers/sparse_solver.cpp, with
# whatever BLAS/LAPACK the system selects (OpenBLAS from scripts/setup).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
target_include_directories(pageturn_models PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(pageturn_models PRIVATE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
# The cone's vertex loop vectorises only when sqrt need not set errno (nothing in
# models/ reads errno; results are the same).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(geometric/cone.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
