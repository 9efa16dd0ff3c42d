# The binaries people run: the `modalbench` command-line tool and the
# `modalbench-bench` Google Benchmark timing binary.
add_executable(modalbench
  cli/main.cc
  cli/analyze.cc
  cli/json.cc
  cli/list.cc
  cli/output_file.cc
  cli/reference.cc
  cli/run.cc
  cli/scenario_options.cc
)
target_link_libraries(modalbench PRIVATE
  modalbench::core modalbench::scenarios modalbench::engines
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json modalbench::warnings)

if(MODALBENCH_BUILD_BENCHMARKS)
  add_executable(modalbench-bench
    timing/reference_bench.cc
  )
  target_link_libraries(modalbench-bench PRIVATE
    modalbench::core modalbench::scenarios benchmark::benchmark_main modalbench::warnings)
endif()
