// `modalbench cost`: the CPU time per simulated second each variant needs
// to reach RMS theta errors of 1e-3, 1e-6 and 1e-9 rad, from a sweep and
// modalbench-bench's timings (bench/cost/cost.h), and its efficiency at the
// scenario's own dt: tables on stdout, or JSON, and a CSV.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "bench/cost/cost.h"
#include "bench/records/benchmark_results.h"
#include "bench/records/json.h"
#include "bench/records/manifest.h"
#include "bench/records/summary.h"
#include "core/error.h"

namespace modalbench::cli {
namespace {

namespace fs = std::filesystem;

std::string cell(const cost::TargetCost& t) {
  if (!cost::reached(t.reach)) return std::string(cost::reach_text(t.reach));
  std::string s = fmt::format("{}{:.3g} s/s at dt {:.3g}",
                              t.reach == cost::Reach::kAtCoarsest ? "<= " : "", t.cost, t.dt);
  if (t.reach == cost::Reach::kOutsideRange) s += " (outside the asymptotic range)";
  if (t.reach == cost::Reach::kMeasured) s += " (measured)";
  return s;
}

}  // namespace

int run_cost(const CostOptions& options) {
  if (!fs::is_directory(options.results)) {
    throw InputError(fmt::format("{}: no such results folder (write one with modalbench sweep)",
                                 options.results));
  }
  const fs::path summary_path = fs::path(options.results) / "summary.json";
  const std::vector<SummaryRow> summary = read_summary(summary_path.string());
  const BenchmarkResults bench = read_benchmark_results(options.bench);
  // Without a manifest the variants are unknown; a damaged one is named.
  const fs::path manifest_path = fs::path(options.results) / "manifest.json";
  std::optional<Manifest> manifest;
  if (std::error_code ec; fs::exists(manifest_path, ec)) {
    manifest = read_manifest(manifest_path.string());
  }

  // Only the scenarios asked for, each of which must be in the sweep.
  std::vector<std::string> in_sweep;
  for (const SummaryRow& row : summary) {
    if (std::find(in_sweep.begin(), in_sweep.end(), row.scenario) == in_sweep.end()) {
      in_sweep.push_back(row.scenario);
    }
  }
  for (const std::string& s : options.scenarios) {
    if (std::find(in_sweep.begin(), in_sweep.end(), s) == in_sweep.end()) {
      throw InputError(fmt::format("--scenario: '{}' is not a scenario of {}; allowed: {}", s,
                                   summary_path.string(), fmt::join(in_sweep, ", ")));
    }
  }
  std::vector<SummaryRow> rows;
  for (const SummaryRow& row : summary) {
    if (options.scenarios.empty() || std::find(options.scenarios.begin(), options.scenarios.end(),
                                               row.scenario) != options.scenarios.end()) {
      rows.push_back(row);
    }
  }
  const std::vector<VariantInfo> variants =
      manifest ? manifest->variants : std::vector<VariantInfo>{};
  const std::vector<cost::VariantCost> table =
      cost::cost_table(rows, variants, bench, cost::kTargets,
                       cost::scenario_dts(rows, manifest ? &*manifest : nullptr));
  int timed = 0;
  for (const cost::VariantCost& c : table) {
    for (const cost::LadderPoint& p : c.ladder.points) timed += std::isfinite(p.cost) ? 1 : 0;
  }
  if (timed == 0) {
    throw InputError(
        fmt::format("{} and {}: no sweep job has a step/ benchmark at its variant, scenario and "
                    "dt (run modalbench-bench on the sweep's steps)",
                    summary_path.string(), options.bench));
  }
  if (!options.out.empty()) write_csv(options.out, cost::kCsvColumns, cost::cost_csv_rows(table));
  if (options.json) {
    fmt::print("{}\n", cost::cost_json(table).dump(2));
    return 0;
  }
  std::string scenario;
  for (const cost::VariantCost& c : table) {
    if (c.ladder.scenario != scenario) {
      scenario = c.ladder.scenario;
      fmt::print("\n{}: CPU seconds per simulated second to reach an RMS theta error (rad)\n\n",
                 scenario);
      fmt::print("| variant | evaluations per step |");
      for (double t : cost::kTargets) fmt::print(" {:g} |", t);
      fmt::print(" efficiency (1/rad) |\n|---|---:|");
      for (std::size_t i = 0; i < std::size(cost::kTargets); ++i) fmt::print("---|");
      fmt::print("---:|\n");
    }
    fmt::print("| {}:{} | {} |", c.ladder.engine, c.ladder.variant,
               std::isfinite(c.evaluations_per_step) ? fmt::format("{:.4g}", c.evaluations_per_step)
                                                     : "-");
    for (const cost::TargetCost& t : c.targets) fmt::print(" {} |", cell(t));
    fmt::print(" {} |\n", std::isfinite(c.efficiency)
                              ? fmt::format("{:.3g} at dt {:g}", c.efficiency, c.efficiency_dt)
                              : c.efficiency_note);
  }
  if (!options.out.empty()) fmt::print(stderr, "cost: wrote {}\n", options.out);
  return 0;
}

Command add_cost_command(CLI::App& app) {
  auto o = std::make_shared<CostOptions>();
  CLI::App* cost = app.add_subcommand(
      "cost",
      "The CPU time per simulated second each variant needs to reach RMS theta errors of 1e-3, "
      "1e-6 and 1e-9 rad, and its efficiency");
  cost->add_option("results", o->results, "A sweep's results folder")
      ->required()
      ->type_name("RESULTS_DIR");
  cost->add_option("--bench", o->bench, "modalbench-bench JSON output")
      ->required()
      ->type_name("BENCH.json");
  cost->add_option("--scenario", o->scenarios,
                   "Only this scenario of the sweep (repeatable; default: every one)")
      ->type_name("NAME");
  cost->add_option("--out", o->out, "Also write the table as CSV to this file")->type_name("FILE");
  cost->add_flag("--json", o->json, "Print the table as JSON");
  return {cost, [o] { return run_cost(*o); }};
}

}  // namespace modalbench::cli
