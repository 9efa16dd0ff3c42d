# modalbench::sweep: the job matrix, its jobs, summaries, convergence, merge.

# The default sweep, compiled in.
modalbench_embed_text(default_sweep_cc ${PROJECT_SOURCE_DIR}/scenarios/default-sweep.toml
  modalbench::sweep::default_sweep_toml bench/sweep/spec.h)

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
