# modalbench::report: a sweep's results folder (and timings) as a report.

# docs/model.md, compiled in: every report carries the specification it cites.
modalbench_embed_text(model_md_cc ${PROJECT_SOURCE_DIR}/docs/model.md
  modalbench::report::model_specification bench/report/sections.h)

add_library(modalbench_report STATIC
  ${model_md_cc}
  data.cc
  document.cc
  figures.cc
  folder.cc
  model_page.cc
  plot.cc
  ranking.cc
  report.cc
  results.cc
  sections.cc
  sections_findings.cc
  sections_baseline.cc
  sections_cost.cc
  sections_coverage.cc
  sections_precision.cc
  sections_damping.cc
  sections_frf.cc
  sections_stability.cc
  sections_verdict.cc
  sections_versions.cc
  sections_words.cc
  system.cc
  verdict.cc
  versions.cc
)
add_library(modalbench::report ALIAS modalbench_report)
target_link_libraries(modalbench_report
  PUBLIC modalbench::records
  PRIVATE modalbench::compare modalbench::cost modalbench::sweep fmt::fmt
          PkgConfig::MD4C_HTML
          modalbench::warnings)
# Includes the header of the commit built.
add_dependencies(modalbench_report modalbench_build_info)
