// modalbench: the command-line tool. Parses the command line and dispatches
// to the subcommands of commands.h; maps errors to exit codes (0 success,
// 2 bad input or usage, 1 any other failure) with a one-line message.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench/cli/commands.h"
#include "bench/common/process.h"
#include "core/error.h"
#include "core/parse.h"

namespace {

// An error message as the one line the README promises: a line break or
// other control character in it (from a value, a path, an engine's own
// message) is spelled out rather than printed.
std::string one_line(const char* message) {
  return modalbench::printable(message, std::string::npos);
}

// Every command, in the order the help lists them.
constexpr modalbench::cli::Command (*kCommands[])(CLI::App&) = {
    modalbench::cli::add_list_command,    modalbench::cli::add_run_command,
    modalbench::cli::add_sweep_command,   modalbench::cli::add_merge_command,
    modalbench::cli::add_analyze_command, modalbench::cli::add_reference_command,
    modalbench::cli::add_timing_command,  modalbench::cli::add_workprecision_command,
    modalbench::cli::add_cost_command,    modalbench::cli::add_frf_command,
    modalbench::cli::add_score_command,   modalbench::cli::add_stability_command,
    modalbench::cli::add_report_command,  modalbench::cli::add_compare_command,
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "modalbench: physics engines benchmarked on a 2-DOF pendulum-spring-cart with a known "
      "answer (docs/model.md).",
      "modalbench"};
  app.require_subcommand(1, 1);
  app.set_help_all_flag("--help-all", "Show the help of every subcommand");

  std::vector<modalbench::cli::Command> commands;
  for (const auto add : kCommands) commands.push_back(add(app));

  // An option given an empty value ('--out ""', '--engine ""') is an error,
  // never a default or a no-op: every option and argument that takes a value.
  for (CLI::App* sub : app.get_subcommands({})) {
    for (CLI::Option* opt : sub->get_options()) {
      if (opt->get_type_size() == 0) continue;  // a flag
      opt->check(CLI::Validator(
          [what = opt->get_type_name()](const std::string& value) {
            if (!value.empty()) return std::string();
            return fmt::format("'' is empty; give {}", what == "TEXT" ? "a value" : what);
          },
          "", "non-empty"));
    }
  }

  // An unknown first word is a mistyped command: say so, with the nearest
  // one, rather than CLI11's "a subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      const std::string near = modalbench::closest_match(argv[1], names);
      std::string all;
      for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
      std::fprintf(
          stderr, "modalbench: unknown command '%s'%s (commands: %s)\n", one_line(argv[1]).c_str(),
          near.empty() ? "" : fmt::format("; did you mean '{}'?", near).c_str(), all.c_str());
      return 2;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "modalbench: %s (see 'modalbench --help')\n", one_line(e.what()).c_str());
    return 2;
  }

  try {
    for (const modalbench::cli::Command& command : commands) {
      if (*command.app) return command.run();
    }
    return 2;  // unreachable: require_subcommand(1, 1)
  } catch (const modalbench::InputError& e) {
    std::fprintf(stderr, "modalbench: %s\n", one_line(e.what()).c_str());
    return 2;
  } catch (const modalbench::Interrupted& e) {
    // Its children killed and its temporaries removed on the way here.
    std::fprintf(stderr, "modalbench: %s; nothing was written\n", one_line(e.what()).c_str());
    return 128 + e.signal();
  } catch (const std::bad_alloc&) {
    // The readers refuse inputs past their caps and name the file when
    // memory runs out; this is the last resort for any other allocation.
    std::fprintf(stderr,
                 "modalbench: error: out of memory (the inputs or the run asked for more than "
                 "this machine has)\n");
    return 1;
  } catch (const nlohmann::json::exception& e) {
    // Every reader checks a value's type before it takes it; should one
    // not, the library's words are kept without its tag.
    std::string why = e.what();
    if (const auto at = why.find("] "); at != std::string::npos) why = why.substr(at + 2);
    std::fprintf(stderr, "modalbench: error: a JSON value of an unexpected kind (%s)\n",
                 one_line(why.c_str()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "modalbench: error: %s\n", one_line(e.what()).c_str());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "modalbench: error: an unknown failure\n");
    return 1;
  }
}
