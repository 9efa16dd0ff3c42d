// modalbench-bench: the Google Benchmark timing binary. Takes every standard
// --benchmark_* flag, with one default changed: repetitions are randomly
// interleaved (--benchmark_enable_random_interleaving=true) unless the flag is
// given, so that the benchmarks whose times are compared (a variant's step
// and its engine's own step) are measured side by side, not minutes apart.
// One flag of its own:
//   --modalbench_reset=duration|never  whether a timed run goes back to the
//       scenario's initial state after each scenario duration (default) or
//       runs on (step_bench.h).
// Its context (--benchmark_format=json's "context") records what a result
// depends on: the commit, the build, the CPU, each engine's version and
// precision, and how busy the machine was: the load average at the start
// and, in the --benchmark_out file, at the end.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "bench/common/build_info.h"
#include "bench/common/output_file.h"
#include "bench/common/process.h"
#include "bench/sweep/spec.h"
#include "bench/timing/floor_bench.h"
#include "bench/timing/step_bench.h"
#include "core/error.h"
#include "core/parse.h"
#include "engines/registry.h"

namespace {

using modalbench::timing::Reset;

// An engine's version and precision (its variants', "mixed" when they
// differ), as the engine declares them: no model is built to learn them.
void add_engine_context(const modalbench::Engine& e) {
  std::string precision;
  for (const modalbench::Variant& v : e.variants) {
    const std::string p = v.precision == modalbench::Precision::kFloat ? "float" : "double";
    precision = precision.empty() || precision == p ? p : "mixed";
  }
  benchmark::AddCustomContext(fmt::format("engine.{}.version", e.name), e.version());
  benchmark::AddCustomContext(fmt::format("engine.{}.precision", e.name), precision);
}

// The time steps of the default sweep (scenarios/default-sweep.toml).
std::vector<double> default_sweep_dts() {
  const toml::table sweep = toml::parse(modalbench::sweep::default_sweep_toml());
  std::vector<double> dts;
  if (const toml::array* a = sweep["dt"].as_array()) {
    for (const toml::node& n : *a) dts.push_back(n.value<double>().value_or(0.0));
  }
  return dts;
}

// The load average over 1, 5 and 15 minutes as /proc/loadavg writes it
// ("0.52 0.61 0.70"), or empty when the system does not say.
std::string load_average() {
  double load[3];
  if (getloadavg(load, 3) != 3) return "";
  return fmt::format("{:.2f} {:.2f} {:.2f}", load[0], load[1], load[2]);
}

// `json` (Google Benchmark's JSON, whose context is written before the first
// benchmark runs) with `key`: `value` added at the top of its context, so
// that a figure known only at the end is beside the others; unchanged if it
// has no context.
std::string with_context(std::string json, const std::string& key, const std::string& value) {
  constexpr std::string_view kContext = "\"context\": {\n";
  const std::size_t at = json.find(kContext);
  if (at == std::string::npos || value.empty()) return json;
  json.insert(at + kContext.size(), fmt::format("    \"{}\": \"{}\",\n", key, value));
  return json;
}

// Both reporters of a run: what the terminal shows, and what the output
// file gets (none without --benchmark_out). Google Benchmark writes why it
// ran nothing to this reporter's error stream.
class TeeReporter : public benchmark::BenchmarkReporter {
 public:
  TeeReporter(benchmark::BenchmarkReporter* display, benchmark::BenchmarkReporter* file)
      : display_(display), file_(file) {}
  bool ReportContext(const Context& context) override {
    const bool go_on = display_->ReportContext(context);
    return (file_ == nullptr || file_->ReportContext(context)) && go_on;
  }
  void ReportRuns(const std::vector<Run>& runs) override {
    display_->ReportRuns(runs);
    if (file_ != nullptr) file_->ReportRuns(runs);
  }
  void Finalize() override {
    display_->Finalize();
    if (file_ != nullptr) file_->Finalize();
  }

 private:
  benchmark::BenchmarkReporter* display_;
  benchmark::BenchmarkReporter* file_;
};

// Why a Google Benchmark flag's value is refused, or empty: the values it
// would abort on (a repetition count below 1), print its usage and exit 0
// on (an unknown format), or run nothing with (a minimum time <= 0).
std::string refused_flag(std::string_view arg) {
  auto value_of = [&](std::string_view flag) -> std::optional<std::string> {
    if (!arg.starts_with(flag)) return std::nullopt;
    return std::string(arg.substr(flag.size()));
  };
  if (const auto v = value_of("--benchmark_format=")) {
    if (*v == "console" || *v == "json" || *v == "csv") return "";
    return fmt::format("--benchmark_format: '{}' is not a format; allowed: console, json, csv",
                       modalbench::printable(*v, 40));
  }
  if (const auto v = value_of("--benchmark_repetitions=")) {
    const std::optional<double> n = modalbench::parse_number(*v);
    if (n && *n >= 1.0 && *n <= 1e6 && *n == std::floor(*n) &&
        v->find_first_not_of("0123456789") == std::string::npos) {
      return "";
    }
    return fmt::format(
        "--benchmark_repetitions: '{}' is not a repetition count; allowed: a whole number from 1 "
        "to 1000000",
        modalbench::printable(*v, 40));
  }
  if (const auto v = value_of("--benchmark_min_time=")) {
    const std::optional<double> t = modalbench::parse_number(*v);
    if (t && std::isfinite(*t) && *t > 0.0) return "";
    return fmt::format("--benchmark_min_time: '{}' is not a time; allowed: seconds > 0, e.g. 0.5",
                       modalbench::printable(*v, 40));
  }
  return "";
}

// The one-line reason Google Benchmark ran no benchmark (what it wrote to
// `why`), for the filter given.
std::string nothing_ran(const std::string& why, const std::string& filter) {
  const std::string line = why.substr(0, why.find('\n'));
  constexpr std::string_view kBadRegex = "Could not compile benchmark re: ";
  if (line.starts_with(kBadRegex)) {
    return fmt::format("--benchmark_filter={}: not a regular expression (POSIX extended): {}",
                       modalbench::printable(filter, 80), line.substr(kBadRegex.size()));
  }
  if (line.starts_with("Failed to match any benchmarks")) {
    return fmt::format(
        "--benchmark_filter={}: matches no benchmark (list them with "
        "--benchmark_list_tests=true)",
        modalbench::printable(filter, 80));
  }
  return fmt::format("no benchmark ran: {}", modalbench::printable(line, 200));
}

}  // namespace

int main(int argc, char** argv) {
  // Our own flag, taken out of argv before Google Benchmark sees it.
  Reset reset = Reset::kEveryDuration;
  std::string reset_name = "duration";
  constexpr std::string_view kResetFlag = "--modalbench_reset=";
  constexpr std::string_view kInterleaveFlag = "--benchmark_enable_random_interleaving";
  // --benchmark_out and its format are ours too: Google Benchmark writes the
  // file without checking a single write (a full disk left a truncated JSON
  // and exit 0); modalbench-bench writes it whole or not at all.
  constexpr std::string_view kOutFlag = "--benchmark_out=";
  constexpr std::string_view kOutFormatFlag = "--benchmark_out_format=";
  constexpr std::string_view kFilterFlag = "--benchmark_filter=";
  std::string out_path, out_format = "json", filter = ".";
  bool interleave_given = false;
  std::string interleave_value;  // as given: "true", "false", ...
  std::vector<char*> args(argv, argv + argc);
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with(kInterleaveFlag)) {
      interleave_given = true;
      const std::string_view value = arg.substr(kInterleaveFlag.size());
      interleave_value = value.starts_with('=') ? std::string(value.substr(1)) : "true";
    }
    if (arg.starts_with(kFilterFlag)) filter = std::string(arg.substr(kFilterFlag.size()));
    if (arg.starts_with(kOutFlag)) {
      out_path = std::string(arg.substr(kOutFlag.size()));
      if (out_path.empty()) {
        std::fprintf(stderr, "modalbench-bench: --benchmark_out='': give the file to write\n");
        return 2;
      }
    } else if (arg.starts_with(kOutFormatFlag)) {
      out_format = std::string(arg.substr(kOutFormatFlag.size()));
      if (out_format != "json" && out_format != "console") {
        std::fprintf(stderr,
                     "modalbench-bench: --benchmark_out_format: '%s' is not a format; allowed: "
                     "json, console (Google Benchmark deprecates its csv)\n",
                     out_format.c_str());
        return 2;
      }
    } else if (const std::string refused = refused_flag(arg); !refused.empty()) {
      std::fprintf(stderr, "modalbench-bench: %s\n", refused.c_str());
      return 2;
    } else if (arg.starts_with(kResetFlag)) {
      reset_name = std::string(arg.substr(kResetFlag.size()));
      if (reset_name == "never") {
        reset = Reset::kNever;
      } else if (reset_name != "duration") {
        std::fprintf(stderr,
                     "modalbench-bench: --modalbench_reset: '%s' is not a reset policy; allowed: "
                     "duration, never\n",
                     reset_name.c_str());
        return 2;
      }
    } else {
      args[static_cast<std::size_t>(kept++)] = argv[i];
    }
  }
  args.resize(static_cast<std::size_t>(kept));
  std::string interleave = fmt::format("{}=true", kInterleaveFlag);
  if (!interleave_given) args.push_back(interleave.data());
  argc = static_cast<int>(args.size());
  args.push_back(nullptr);

  benchmark::Initialize(&argc, args.data());
  if (benchmark::ReportUnrecognizedArguments(argc, args.data())) return 2;

  namespace info = modalbench::build_info;
  benchmark::AddCustomContext("modalbench_version", info::kModalbenchVersion);
  benchmark::AddCustomContext("modalbench_commit", info::kGitCommit);
  benchmark::AddCustomContext("compiler", info::kCompiler);
  benchmark::AddCustomContext("build_type", info::kBuildType);
  benchmark::AddCustomContext("cxx_flags", info::kCxxFlags);
  benchmark::AddCustomContext("cpu_model", modalbench::cpu_model());
  if (const std::string load = load_average(); !load.empty()) {
    benchmark::AddCustomContext("load_average_before", load);
  }
  benchmark::AddCustomContext("reset", reset_name);
  benchmark::AddCustomContext(
      "random_interleaving",
      interleave_given ? fmt::format("{} (as given on the command line)", interleave_value)
                       : "true (modalbench-bench's default)");
  for (const modalbench::Engine* e : modalbench::registered_engines()) add_engine_context(*e);

  modalbench::timing::register_step_benchmarks(default_sweep_dts(), reset);
  modalbench::timing::register_floor_check_benchmarks();
  // Google Benchmark's reason when it runs nothing: a filter that matches
  // no benchmark or is no regular expression is an error, not an empty run.
  std::ostringstream why;
  if (out_path.empty()) {
    TeeReporter display(benchmark::CreateDefaultDisplayReporter(), nullptr);
    display.SetErrorStream(&why);
    if (benchmark::RunSpecifiedBenchmarks(&display) == 0) {
      std::fprintf(stderr, "modalbench-bench: %s\n", nothing_ran(why.str(), filter).c_str());
      return 2;
    }
    benchmark::Shutdown();
    return 0;
  }
  try {
    // Opened first, so that a file that cannot be written stops the run
    // before it starts, not after.
    modalbench::OutputFile out(out_path, "--benchmark_out");
    std::ostringstream text;
    std::unique_ptr<benchmark::BenchmarkReporter> file;
    if (out_format == "json") file = std::make_unique<benchmark::JSONReporter>();
    if (out_format == "console") {
      file = std::make_unique<benchmark::ConsoleReporter>(benchmark::ConsoleReporter::OO_None);
    }
    file->SetOutputStream(&text);
    file->SetErrorStream(&std::cerr);
    TeeReporter tee(benchmark::CreateDefaultDisplayReporter(), file.get());
    tee.SetErrorStream(&why);
    if (benchmark::RunSpecifiedBenchmarks(&tee) == 0) {
      throw modalbench::InputError(
          fmt::format("{}; nothing written to {}", nothing_ran(why.str(), filter), out_path));
    }
    out.write(out_format == "json" ? with_context(text.str(), "load_average_after", load_average())
                                   : text.str());
    out.commit();
  } catch (const modalbench::InputError& e) {
    std::fprintf(stderr, "modalbench-bench: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "modalbench-bench: error: %s (nothing written to %s)\n", e.what(),
                 out_path.c_str());
    return 1;
  }
  benchmark::Shutdown();
  return 0;
}
