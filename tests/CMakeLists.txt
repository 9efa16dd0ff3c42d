include(GoogleTest)

# modalbench_test(<name> <source>...): one GoogleTest binary, its tests
# registered with ctest one by one.
function(modalbench_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE
    modalbench::core modalbench::scenarios GTest::gtest_main modalbench::warnings)
  target_compile_definitions(${name} PRIVATE MODALBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

modalbench_test(core_test
  core/integrators_test.cc
  core/metrics_test.cc
  core/model_test.cc
  core/modal_test.cc
  core/modal_damped_test.cc
  core/paper_test.cc
  core/reference_test.cc
  core/spherical_test.cc
)
modalbench_test(scenarios_test
  scenarios/scenario_test.cc
  scenarios/scenario_input_test.cc
  scenarios/spherical_scenario_test.cc
)
# bench/common's process and file machinery on its own (no engine, no
# command). Its tests fork and wait; the time-out ends one that hangs.
add_executable(common_test
  common/job_pool_test.cc
  common/output_file_test.cc
  common/process_test.cc
)
target_link_libraries(common_test PRIVATE
  modalbench::bench_common GTest::gtest_main fmt::fmt modalbench::warnings)
gtest_discover_tests(common_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
# The command-line tool, run as a user would: one binary per part of bench/.
# modalbench_cli_test(<name> <source>...): a test that runs `modalbench`.
function(modalbench_cli_test name)
  modalbench_test(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE modalbench::run nlohmann_json::nlohmann_json fmt::fmt)
  target_compile_definitions(${name} PRIVATE
    MODALBENCH_CLI="$<TARGET_FILE:modalbench>"
    # where tests leave what a person may want to look at (the report's screenshot)
    MODALBENCH_TEST_ARTIFACTS="${CMAKE_BINARY_DIR}/test-artifacts")
  add_dependencies(${name} modalbench)
endfunction()

modalbench_cli_test(cli_test cli/cli_test.cc cli/cli_limits_test.cc cli/analyze_damped_test.cc)
# The sweep, and the results contract of sweep, merge and the timing binary.
modalbench_cli_test(sweep_test sweep/sweep_test.cc sweep/contract_test.cc
  sweep/engine_options_test.cc)
if(MODALBENCH_BUILD_BENCHMARKS)
  target_compile_definitions(sweep_test PRIVATE MODALBENCH_BENCH="$<TARGET_FILE:modalbench-bench>")
  add_dependencies(sweep_test modalbench-bench)
endif()
find_package(Git REQUIRED)
target_compile_definitions(sweep_test PRIVATE MODALBENCH_GIT="${GIT_EXECUTABLE}")
# Two runs compared: modalbench compare and the report's baseline section.
modalbench_cli_test(compare_test compare/compare_test.cc compare/compare_variants_test.cc)
# The adversarial suite (tests/adversarial/): the tool run as a careless or
# hostile user would, one binary per class of input; each test asserts the
# exit code, the one-line message, and that every file the user had is still
# there.
modalbench_cli_test(adversarial_concurrency_test adversarial/concurrency_test.cc)
modalbench_cli_test(adversarial_job_identity_test adversarial/job_identity_test.cc)
modalbench_cli_test(adversarial_names_test adversarial/names_test.cc)
modalbench_cli_test(adversarial_output_folders_test adversarial/output_folders_test.cc)
modalbench_cli_test(adversarial_children_test adversarial/children_test.cc)
modalbench_cli_test(adversarial_exit_codes_test adversarial/exit_codes_test.cc)
if(MODALBENCH_BUILD_BENCHMARKS)
  target_compile_definitions(adversarial_exit_codes_test PRIVATE
    MODALBENCH_BENCH="$<TARGET_FILE:modalbench-bench>")
  add_dependencies(adversarial_exit_codes_test modalbench-bench)
endif()
modalbench_cli_test(adversarial_readers_test adversarial/readers_test.cc)

# The frequency response: its library directly and the command through the binary.
modalbench_cli_test(frf_test frf/frf_test.cc frf/frf_cli_test.cc)
target_link_libraries(frf_test PRIVATE modalbench::frf)

# Scoring another tool's trajectory: the command, the Python worked example
# (run with Debian's python3, not one earlier in PATH) against core's own
# schemes, and docs/results-format.md against the files the code writes.
find_program(MODALBENCH_DEBIAN_PYTHON3_SCORE python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
modalbench_cli_test(score_test score/score_test.cc score/results_format_test.cc
  score/declared_test.cc)
target_link_libraries(score_test PRIVATE modalbench::score)
target_compile_definitions(score_test PRIVATE MODALBENCH_PYTHON3="${MODALBENCH_DEBIAN_PYTHON3_SCORE}")

# The report, through the command and its document and plotting pieces on
# their own.
modalbench_cli_test(report_test report/report_test.cc report/document_test.cc
  report/precision_section_test.cc report/verdict_test.cc report/figures_test.cc
  report/damping_section_test.cc report/stability_section_test.cc
  report/model_page_test.cc report/versions_test.cc)
target_link_libraries(report_test PRIVATE modalbench::report)
target_compile_definitions(report_test PRIVATE MODALBENCH_CHROMIUM="${CHROMIUM_EXECUTABLE}")

# The repository itself: what a clone must carry and must not cite.
modalbench_test(docs_test docs/docs_test.cc)
target_link_libraries(docs_test PRIVATE modalbench::engines fmt::fmt)
target_compile_definitions(docs_test PRIVATE MODALBENCH_GIT="${GIT_EXECUTABLE}")

# The timing binary's tests, with Google Benchmark's compare.py (Debian's
# libbenchmark-tools; it imports scipy).
if(MODALBENCH_BUILD_BENCHMARKS)
  find_file(MODALBENCH_COMPARE_PY compare.py PATHS /usr/share/benchmark NO_DEFAULT_PATH)
  # Debian's own python3, which has Debian's scipy (not one earlier in PATH).
  find_program(MODALBENCH_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT MODALBENCH_COMPARE_PY OR NOT MODALBENCH_DEBIAN_PYTHON3)
    message(FATAL_ERROR "Google Benchmark's compare.py (/usr/share/benchmark) or python3 not "
      "found in /usr/bin: apt-get install libbenchmark-tools python3-scipy (scripts/install-deps.sh does)")
  endif()
  execute_process(COMMAND ${MODALBENCH_DEBIAN_PYTHON3} -c "import scipy"
    RESULT_VARIABLE scipy_missing OUTPUT_QUIET ERROR_QUIET)
  if(scipy_missing)
    message(FATAL_ERROR "compare.py needs scipy: apt-get install python3-scipy "
      "(scripts/install-deps.sh does)")
  endif()
  modalbench_cli_test(timing_test timing/bench_test.cc)
  target_compile_definitions(timing_test PRIVATE
    MODALBENCH_BENCH="$<TARGET_FILE:modalbench-bench>"
    MODALBENCH_COMPARE_PY="${MODALBENCH_COMPARE_PY}"
    MODALBENCH_PYTHON3="${MODALBENCH_DEBIAN_PYTHON3}")
  add_dependencies(timing_test modalbench-bench)
endif()

# The conformance suite runs on every registered variant; an engine's own
# tests, if it has any, are tests/engines/<name>_test.cc.
set(engine_tests engines/conformance_test.cc engines/conformance_damping_test.cc
  engines/conformance_schemes_test.cc run/run_test.cc engines/allocation_counter.cc
  engines/precision_test.cc)
foreach(name IN LISTS MODALBENCH_ENGINES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/engines/${name}_test.cc)
    list(APPEND engine_tests engines/${name}_test.cc)
  endif()
endforeach()
modalbench_test(engines_test ${engine_tests})
target_link_libraries(engines_test PRIVATE modalbench::run fmt::fmt)
# The harness's side of external engines, on a test engine whose driver
# takes core's own step (tests/engines/external/fixture/; needs only Node).
find_program(MODALBENCH_TEST_NODE node)
if(MODALBENCH_TEST_NODE)
  modalbench_test(external_engine_test engines/external/external_engine_test.cc)
  target_link_libraries(external_engine_test PRIVATE modalbench::run modalbench::engine_external
    fmt::fmt)
  target_compile_definitions(external_engine_test PRIVATE
    MODALBENCH_FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/engines/external/fixture")
endif()

# The stability boundary: its search on core's own schemes against the
# theory (the library directly) and `modalbench stability` through the binary.
modalbench_cli_test(stability_test stability/stability_test.cc stability/stability_cli_test.cc)
target_link_libraries(stability_test PRIVATE modalbench::stability)

# The cost to reach an accuracy: its functions on synthetic work-precision
# curves, and `modalbench cost` through the binary.
modalbench_cli_test(cost_test cost/cost_test.cc cost/cost_cli_test.cc)
target_link_libraries(cost_test PRIVATE modalbench::cost)

# The records every stage hands the next: written, read back, and damage named.
modalbench_test(records_test records/records_test.cc)
target_link_libraries(records_test PRIVATE modalbench::records)
# frf.json and stability.json, the same way.
modalbench_test(frf_stability_test records/frf_stability_test.cc)
target_link_libraries(frf_stability_test PRIVATE modalbench::records)
# The timings' spread, ties and column check, on fixture benchmark files.
modalbench_test(timing_spread_test timing/spread_test.cc)
target_link_libraries(timing_spread_test PRIVATE modalbench::records fmt::fmt
  nlohmann_json::nlohmann_json)
# compare.json and a trajectory file's header as records: round trips and damage named.
modalbench_test(compare_record_test records/compare_record_test.cc
  records/trajectory_header_test.cc)
target_link_libraries(compare_record_test PRIVATE modalbench::records)
# The stages that read results need no engine: report, compare and cost with
# every engine off give the same bytes, and no such library links an engine.
find_program(MODALBENCH_PYTHON3_LAYERING python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME EngineFree.ReportCompareAndCostNeedNoEngine
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/records/engine_free_test.sh ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE_DIR:modalbench> ${CMAKE_BINARY_DIR}/engine-free-test
          ${MODALBENCH_PYTHON3_LAYERING})
# COST: the longest test (a second build) starts first, beside the others.
set_tests_properties(EngineFree.ReportCompareAndCostNeedNoEngine PROPERTIES TIMEOUT 2400 COST 100000)
