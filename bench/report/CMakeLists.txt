# modalbench::report: a sweep's results folder (and timings) as a report.

# docs/model.md, compiled in: every report carries the specification it cites.
set(model_md ${PROJECT_SOURCE_DIR}/docs/model.md)
set(model_md_cc ${CMAKE_CURRENT_BINARY_DIR}/model_specification.cc)
add_custom_command(
  OUTPUT ${model_md_cc}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${model_md} -DOUTPUT=${model_md_cc}
          -DFUNCTION=modalbench::report::model_specification -DHEADER=bench/report/sections.h
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${model_md} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding docs/model.md"
  VERBATIM)

add_library(modalbench_report STATIC
  ${model_md_cc}
  data.cc
  document.cc
  figures.cc
  folder.cc
  plot.cc
  ranking.cc
  report.cc
  results.cc
  sections.cc
  sections_findings.cc
  system.cc
)
add_library(modalbench::report ALIAS modalbench_report)
target_link_libraries(modalbench_report
  PUBLIC modalbench::bench_common
  PRIVATE modalbench::sweep modalbench::engines fmt::fmt modalbench::warnings)
# Includes the header of the commit built.
add_dependencies(modalbench_report modalbench_build_info)
