// The words the page uses: each variant as its results describe it, each
// scenario of the sweep, and a glossary of the page's terms.
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/report/sections.h"
#include "core/error.h"
#include "scenarios/scenario.h"

namespace modalbench::report {

namespace {

// A core scheme's name in words.
std::string scheme_words(const std::string& scheme) {
  if (scheme == "semi-implicit-euler") return "semi-implicit (symplectic) Euler, velocities first";
  if (scheme == "semi-implicit-euler-positions-first") {
    return "semi-implicit Euler, positions first";
  }
  if (scheme == "explicit-runge-kutta") return "an explicit Runge-Kutta method";
  if (scheme == "other") return "a scheme of its own";
  return "unknown";
}

// Pairs of one engine's variants that differ only in how they step damping:
// on an undamped scenario they compute the same steps.
std::vector<std::string> damping_only_pairs(const Report& r) {
  std::vector<std::string> out;
  for (const VariantData& a : r.variants) {
    for (const VariantData& b : r.variants) {
      if (&a >= &b || a.engine != b.engine || !a.info || !b.info) continue;
      if (a.info->scheme == b.info->scheme && a.info->nominal_order == b.info->nominal_order &&
          a.info->damping != b.info->damping && !a.info->damping.empty() &&
          !b.info->damping.empty() && a.info->scheme != "other") {
        out.push_back(fmt::format("{} and {}", a.full, b.full));
      }
    }
  }
  return out;
}

}  // namespace

void variants_section(Document& doc, const Report& r) {
  doc.heading(2, "The variants", "variants");
  Table t{{"variant", "what it is", "scheme", "nominal order", "precision", "steps"}, {}};
  std::map<std::string, std::vector<std::string>> by_scheme;
  for (const VariantData& v : r.variants) {
    if (!v.info) {
      t.rows.push_back(
          {v.full, Cell("not recorded in these results", Cell::Tone::kNote), "-", "-", "-", "-"});
      continue;
    }
    const VariantInfo& i = *v.info;
    by_scheme[i.scheme].push_back(v.full);
    const std::optional<bool> controlled = i.accuracy_controlled();
    t.rows.push_back(
        {v.full, Cell(i.description.empty() ? "-" : i.description), scheme_words(i.scheme),
         number(i.nominal_order ? std::to_string(*i.nominal_order) : "-"),
         i.precision.empty() ? "unknown" : i.precision,
         !controlled ? "unknown" : (*controlled ? "accuracy-controlled" : "fixed dt")});
  }
  doc.table("Every variant of the sweep, as its results describe it", std::move(t));
  std::vector<std::string> items;
  for (const auto& [scheme, names] : by_scheme) {
    if (names.size() > 1 && scheme != "other" && !scheme.empty()) {
      items.push_back(fmt::format("{} of the {} variants are one scheme, {}: {}.", names.size(),
                                  r.variants.size(), scheme_words(scheme), fmt::join(names, ", ")));
    }
  }
  const std::vector<std::string> pairs = damping_only_pairs(r);
  if (!pairs.empty()) {
    items.push_back(fmt::format(
        "Differ only in how they step damping, and so give the same answer on an undamped "
        "scenario (c_theta = c_x = 0, as paper): {}.",
        fmt::join(pairs, "; ")));
  }
  if (!items.empty()) doc.list(std::move(items));
}

void scenarios_section(Document& doc, const Report& r) {
  doc.heading(2, "The scenarios", "scenarios");
  Table t{{"scenario", "what it is", "simulated time (s)", "its own dt (s)"}, {}};
  for (const std::string& name : r.scenarios) {
    try {
      const Scenario s = find_scenario(name, {});
      t.rows.push_back({Cell(scenario_label(name)), Cell(s.description), number(sig(s.duration, 4)),
                        number(dt_str(s.dt))});
    } catch (const InputError&) {
      t.rows.push_back({Cell(name),
                        Cell("a scenario file this build cannot find", Cell::Tone::kNote), "-",
                        "-"});
    }
  }
  doc.table("The scenarios of the sweep (docs/model.md gives each parameter)", std::move(t));
}

void glossary_section(Document& doc) {
  doc.heading(2, "Words this page uses", "glossary");
  doc.list({
      "Variant: one way an engine is run (engine:variant, e.g. mujoco:rk4): its integrator and "
      "settings. Job: one variant on one scenario at one time step dt, run in a process of its "
      "own.",
      "Scenario: the system's parameters and initial conditions (The scenarios). paper is the "
      "paper's configuration.",
      "Nonlinear reference: the equations of motion integrated by an adaptive method far more "
      "accurately than any engine; the error of a variant is measured against it. "
      "Eigen-solution: the exact answer of the linearised model.",
      "RMS theta error: the root mean square over the run of the pendulum angle's difference "
      "from the nonlinear reference, in rad.",
      "Observed order: the slope of log error against log dt over the steps where the error "
      "follows a power of dt (the asymptotic range); nominal order: the scheme's own.",
      "The dt ladder: the time steps of the sweep, coarsest first.",
      "Step with read-back: one engine step and reading the state back into the harness; the "
      "engine's own step: the engine's stepping call alone; core's own step: the same scheme "
      "coded directly in the harness, the cost floor.",
      "CPU s per simulated s: the CPU time a step takes divided by dt. Efficiency (1/rad): the "
      "inverse of error times cost, higher is better.",
      "Spread: the interquartile range of a benchmark's repetitions over their median. Two "
      "timings tie when their medians differ by less than their spreads allow; two errors tie "
      "within 10 %.",
      "Upper bound: a cost met already at the coarsest step tried, so the true cost is at most "
      "that; it is listed, never ranked.",
      "Numerical damping: the damping an integrator adds or removes, shown as the damping "
      "ratio fitted to the engine's run minus the one fitted to the reference's.",
      "Stable up to the cap: the stability search found no unstable step below its largest "
      "trial step; the boundary is at least that.",
  });
}

}  // namespace modalbench::report
