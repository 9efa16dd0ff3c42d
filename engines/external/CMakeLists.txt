# The harness's side of external engines: engine.toml's reader, the driver
# process and its protocol, and the Simulation over it.
add_library(modalbench_engine_external STATIC driver.cc external_engine.cc)
add_library(modalbench::engine_external ALIAS modalbench_engine_external)
target_link_libraries(modalbench_engine_external
  PUBLIC modalbench::engine_api
  PRIVATE modalbench::bench_common nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus
          fmt::fmt modalbench::warnings)
