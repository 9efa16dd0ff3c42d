# modalbench::core: the model of docs/model.md, its eigen-solution and the
# nonlinear reference. Knows nothing of engines or scenarios files.
add_library(modalbench_core
  input_file.cc
  model.cc
  names.cc
  metrics.cc
  modal.cc
  paper.cc
  reference.cc
  spherical.cc
)
add_library(modalbench::core ALIAS modalbench_core)
target_include_directories(modalbench_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(modalbench_core
  PUBLIC Eigen3::Eigen Boost::headers
  PRIVATE fmt::fmt modalbench::warnings)
