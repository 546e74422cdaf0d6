add_library(pageturn_models
  error.cpp
  sheet.cpp
  mesh.cpp
  pointer.cpp
  model.cpp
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
# The cone's vertex loop vectorises only when sqrt need not set errno (nothing in
# models/ reads errno; results are the same).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(cone.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
