# modalbench::sweep: the job matrix, its jobs, summaries, convergence, merge.

# The default sweep, compiled in.
set(default_sweep ${PROJECT_SOURCE_DIR}/scenarios/default-sweep.toml)
set(default_sweep_cc ${CMAKE_CURRENT_BINARY_DIR}/default_sweep.cc)
add_custom_command(
  OUTPUT ${default_sweep_cc}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${default_sweep} -DOUTPUT=${default_sweep_cc}
          -DFUNCTION=modalbench::sweep::default_sweep_toml -DHEADER=bench/sweep/spec.h
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${default_sweep} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding the default sweep"
  VERBATIM)

add_library(modalbench_sweep STATIC
  ${default_sweep_cc}
  convergence.cc
  jobs.cc
  merge.cc
  spec.cc
  summary.cc
)
add_library(modalbench::sweep ALIAS modalbench_sweep)
target_link_libraries(modalbench_sweep
  PUBLIC modalbench::bench_common modalbench::engines
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus modalbench::warnings)
# Includes the header of the commit built.
add_dependencies(modalbench_sweep modalbench_build_info)
