# modalbench::report: a sweep's results folder (and timings) as a report.
add_library(modalbench_report STATIC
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
)
add_library(modalbench::report ALIAS modalbench_report)
target_link_libraries(modalbench_report
  PUBLIC modalbench::bench_common
  PRIVATE modalbench::sweep modalbench::engines fmt::fmt modalbench::warnings)
