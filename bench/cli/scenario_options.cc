#include "bench/cli/commands.h"

namespace modalbench::cli {

Scenario ScenarioOptions::resolve() const {
  std::vector<Override> overrides;
  for (const std::string& s : sets) overrides.push_back(parse_override(s));
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return find_scenario(scenario, overrides);
}

}  // namespace modalbench::cli
