// modalbench list: what can be run.
#include <fmt/format.h>

#include "bench/cli/commands.h"

namespace modalbench::cli {

int run_list() {
  fmt::print("Scenarios (built-in; any .toml file works too, see scenarios/README.md):\n");
  for (const BuiltinScenario& b : builtin_scenarios()) {
    const Scenario s = find_scenario(std::string(b.name));
    fmt::print("  {:<18} {}\n", s.name, s.description);
  }
  return 0;
}

}  // namespace modalbench::cli
