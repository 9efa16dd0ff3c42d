#include "bench/records/job_identity.h"

#include <limits>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/common/output_file.h"

namespace modalbench {

std::string digest(std::string_view text) { return fmt::format("{:016x}", fnv1a(text)); }

std::string scenario_digest(const Scenario& s) { return digest(parameters_json(s).dump()); }

std::string sweep_digest(const SweepInputs& inputs) { return digest(to_json(inputs).dump()); }

std::string describe(const JobIdentity& id) {
  return fmt::format("{} on {} (parameters {}), dt {} s, duration {} s, every {} step{}, sweep {}",
                     id.engine, id.scenario, id.scenario_digest, id.dt, id.duration,
                     id.output_every, id.output_every == 1 ? "" : "s",
                     id.sweep.empty() ? "none" : id.sweep);
}

Json to_json(const JobIdentity& id) {
  return {{"engine", id.engine}, {"scenario", id.scenario}, {"scenario_digest", id.scenario_digest},
          {"dt", id.dt},         {"duration", id.duration}, {"output_every", id.output_every},
          {"sweep", id.sweep}};
}

JobIdentity read_identity(const JsonField& j) {
  JobIdentity id;
  id.engine = j["engine"].string();
  id.scenario = j["scenario"].string();
  id.scenario_digest = j["scenario_digest"].string();
  id.dt = j["dt"].positive();
  id.duration = j["duration"].positive();
  id.output_every = j["output_every"].integer(1, std::numeric_limits<std::int64_t>::max());
  id.sweep = j["sweep"].string();
  return id;
}

std::string identity_problem(const std::string& file, const std::optional<JobIdentity>& found,
                             const JobIdentity& expected) {
  if (!found) {
    return fmt::format(
        "{}: records no job identity (written before identities were, or by hand): not trusted "
        "as {}",
        file, describe(expected));
  }
  if (*found == expected) return "";
  // Only what differs, each value beside the one expected.
  std::vector<std::string> differ;
  const auto field = [&](const char* name, const auto& theirs, const auto& ours) {
    if (theirs != ours) differ.push_back(fmt::format("{} {} (this job's: {})", name, theirs, ours));
  };
  field("engine", found->engine, expected.engine);
  field("scenario", found->scenario, expected.scenario);
  field("scenario parameters", found->scenario_digest, expected.scenario_digest);
  field("dt", found->dt, expected.dt);
  field("duration", found->duration, expected.duration);
  field("output_every", found->output_every, expected.output_every);
  field("sweep", found->sweep, expected.sweep);
  return fmt::format("{}: belongs to another job: it records {}", file, fmt::join(differ, ", "));
}

std::optional<Scenario> sweep_scenario(const SweepInputs& inputs, const std::string& name) {
  for (const std::string& given : inputs.scenarios) {
    Scenario s = find_scenario(given);
    if (s.name == name) return s;
  }
  return std::nullopt;
}

std::optional<std::vector<double>> sweep_dts(const SweepInputs& inputs, const std::string& name) {
  for (const std::string& given : inputs.scenarios) {
    if (find_scenario(given).name != name) continue;
    const auto own = inputs.scenario_dts.find(given);
    return own != inputs.scenario_dts.end() ? own->second : inputs.dts;
  }
  return std::nullopt;
}

std::string scenario_mismatch(const Scenario& theirs, const SweepInputs& inputs) {
  if (const auto found = sweep_scenario(inputs, theirs.name)) {
    const Scenario& ours = *found;
    const std::string a = scenario_digest(ours), b = scenario_digest(theirs);
    if (a == b) return "";
    std::vector<std::string> differ;
    const auto mine = parameter_values(ours.parameters, ours.initial);
    const auto other = parameter_values(theirs.parameters, theirs.initial);
    for (std::size_t i = 0; i < mine.size() && i < other.size(); ++i) {
      if (mine[i].second != other[i].second) {
        differ.push_back(fmt::format("{} = {} where the sweep's is {}", mine[i].first,
                                     other[i].second, mine[i].second));
      }
    }
    return fmt::format(
        "scenario '{}' with other values than this sweep's: {} (parameters {}, the sweep's {})",
        theirs.name, fmt::join(differ, ", "), b, a);
  }
  return "";
}

}  // namespace modalbench
