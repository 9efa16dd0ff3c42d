# modalbench::records: every file one stage writes and another reads, one
# type each with its writer and its validating reader. Links no engine, so
# that the stages that only read results (report, compare, cost) do not
# either.
add_library(modalbench_records STATIC
  benchmark_results.cc
  compare.cc
  convergence.cc
  frf.cc
  job_identity.cc
  json.cc
  manifest.cc
  metrics.cc
  stability.cc
  status.cc
  summary.cc
  trajectory_header.cc
  variant_info.cc
)
add_library(modalbench::records ALIAS modalbench_records)
target_link_libraries(modalbench_records
  PUBLIC modalbench::bench_common modalbench::core modalbench::scenarios
         nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt modalbench::warnings)
