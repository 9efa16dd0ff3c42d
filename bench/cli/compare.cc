// modalbench compare: two sweeps' results folders (and their benchmarks)
// compared, with exit 1 when an accuracy metric got worse (bench/compare/
// does the work).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "bench/common/output_file.h"
#include "bench/common/output_folder.h"
#include "bench/compare/compare.h"
#include "bench/records/compare.h"
#include "core/error.h"
#include "core/parse.h"

namespace modalbench::cli {

namespace fs = std::filesystem;

namespace {

// --out: absent, empty, or an earlier comparison's, replaced whole only
// when the new one is (bench/common/output_folder.h).
void write_out(const std::string& out, const compare::Comparison& c) {
  OutputFolder folder(out, "compare");
  write_json((folder.path() / "compare.json").string(), to_json(c));
  OutputFile md((folder.path() / "compare.md").string());
  md.write(compare::comparison_markdown(c));
  md.commit();
  folder.commit();
}

// --variants BEFORE,AFTER into the comparison's two variants.
void take_variants(const std::string& text, compare::Options& options) {
  if (text.empty()) return;
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos || comma == 0 ||
      comma + 1 == text.size()) {
    throw InputError(
        fmt::format("--variants {}: give two variants, BEFORE,AFTER (e.g. --variants "
                    "mujoco:euler,mujoco3:euler)",
                    text));
  }
  options.variant_before = text.substr(0, comma);
  options.variant_after = text.substr(comma + 1);
}

}  // namespace

int run_compare(const CompareOptions& o) {
  compare::Options options;
  options.before = o.before;
  options.after = o.after;
  options.bench_before = o.bench_before;
  options.bench_after = o.bench_after;
  const double tolerance = parse_number(o.tolerance).value_or(std::nan(""));
  if (!std::isfinite(tolerance) || tolerance < 0.0) {
    throw InputError(fmt::format(
        "--tolerance {}: must be a relative tolerance, a number >= 0 (default 1e-6)", o.tolerance));
  }
  options.tolerance = tolerance;
  take_variants(o.variants, options);
  if (o.limit < 0) throw InputError(fmt::format("--limit {}: must be >= 0 (0: all)", o.limit));
  if (!o.out.empty()) check_output_folder(o.out, "compare");  // before the work
  const compare::Comparison c = compare::compare_runs(options);
  std::fputs(compare::comparison_text(c, static_cast<std::size_t>(o.limit)).c_str(), stdout);
  if (!o.out.empty()) {
    write_out(o.out, c);
    fmt::print(stderr, "compare: wrote {}/compare.md and compare.json\n", o.out);
  }
  return c.worse() ? 1 : 0;
}

Command add_compare_command(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* compare = app.add_subcommand(
      "compare",
      "Compare two sweeps' results: every accuracy metric, status and time per step; exit 1 "
      "when one got worse");
  compare->add_option("before", o->before, "The earlier run's results folder")
      ->required()
      ->type_name("BEFORE_DIR");
  compare->add_option("after", o->after, "The later run's results folder")
      ->required()
      ->type_name("AFTER_DIR");
  compare
      ->add_option("--bench-before", o->bench_before,
                   "modalbench-bench's JSON of the earlier run, for the time per step")
      ->type_name("B.json");
  compare->add_option("--bench-after", o->bench_after, "modalbench-bench's JSON of the later run")
      ->type_name("A.json");
  compare
      ->add_option("--variants", o->variants,
                   "Compare two variants instead of each run's variants with themselves: the "
                   "before run's and the after run's (the folders may be the same), their jobs "
                   "matched by scenario and dt")
      ->type_name("BEFORE,AFTER");
  compare
      ->add_option("--tolerance", o->tolerance,
                   "Relative change beyond which a metric is worse (default 1e-6)")
      ->type_name("REL");
  compare
      ->add_option("--out", o->out,
                   "Folder to write compare.md and compare.json into (new, empty, or an earlier "
                   "comparison's)")
      ->type_name("DIR");
  compare->add_option("--limit", o->limit, "Rows of each table on stdout (default 40; 0: all)")
      ->type_name("N");
  return {compare, [o] { return run_compare(*o); }};
}

}  // namespace modalbench::cli
