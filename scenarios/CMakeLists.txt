# modalbench::scenarios: the scenario interface, the TOML loader and the
# built-in scenarios (the .toml files below, compiled in).
set(MODALBENCH_BUILTIN_SCENARIOS
  paper
  paper-point-mass
  large-amplitude
  mode1
  mode2
  stiff
  damped
  forced
  resonance
  spherical
  spherical-large
  spherical-damped
)
set(scenario_files "")
foreach(name IN LISTS MODALBENCH_BUILTIN_SCENARIOS)
  list(APPEND scenario_files ${CMAKE_CURRENT_SOURCE_DIR}/${name}.toml)
endforeach()

set(builtins_cc ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cc)
add_custom_command(
  OUTPUT ${builtins_cc}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${builtins_cc} "-DINPUTS=${scenario_files}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedScenarios.cmake
  DEPENDS ${scenario_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedScenarios.cmake
  COMMENT "Embedding the built-in scenarios"
  VERBATIM)

add_library(modalbench_scenarios scenario.cc read.cc ${builtins_cc})
add_library(modalbench::scenarios ALIAS modalbench_scenarios)
target_link_libraries(modalbench_scenarios
  PUBLIC modalbench::core
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus modalbench::warnings)
