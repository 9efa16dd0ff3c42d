# modalbench::score: a trajectory another tool wrote, read, checked against
# its scenario and measured like a run (docs/results-format.md).
add_library(modalbench_score STATIC
  score.cc
  write.cc
)
add_library(modalbench::score ALIAS modalbench_score)
target_link_libraries(modalbench_score
  PUBLIC modalbench::run
  PRIVATE fmt::fmt modalbench::warnings)
