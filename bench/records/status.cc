#include "bench/records/status.h"

#include <algorithm>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace modalbench {

Json to_json(const JobStatus& s) {
  Json j = {{"engine", s.engine},
            {"scenario", s.scenario},
            {"dt", s.dt},
            {"folder", s.folder},
            {"wall_seconds", s.wall_seconds ? Json(*s.wall_seconds) : Json(nullptr)},
            {"exit_code", s.exit_code ? Json(*s.exit_code) : Json(nullptr)},
            {"signal", s.signal ? Json(*s.signal) : Json(nullptr)},
            {"message", s.message},
            {"status", s.status}};
  if (s.external) {
    j["external"] = true;
    j["tool"] = s.tool;
    j["tool_version"] = s.tool_version;
    j["file"] = s.file;
  }
  if (s.identity) j["identity"] = to_json(*s.identity);
  return j;
}

std::string external_identity_problem(const std::string& file, const JobStatus& s,
                                      const SweepInputs& inputs) {
  const std::string sweep = sweep_digest(inputs);
  if (!s.identity) {
    JobIdentity expected;
    expected.engine = s.engine;
    expected.scenario = s.scenario;
    expected.dt = s.dt;
    expected.sweep = sweep;
    return identity_problem(file, s.identity, expected);
  }
  const JobIdentity& id = *s.identity;
  if (id.engine != s.engine || id.scenario != s.scenario || id.dt != s.dt || id.sweep != sweep) {
    JobIdentity expected = id;
    expected.engine = s.engine;
    expected.scenario = s.scenario;
    expected.dt = s.dt;
    expected.sweep = sweep;
    return identity_problem(file, s.identity, expected);
  }
  if (const auto ours = sweep_scenario(inputs, id.scenario)) {
    if (const std::string a = scenario_digest(*ours); a != id.scenario_digest) {
      return fmt::format(
          "{}: records scenario '{}' with parameters {}, not this sweep's '{}' (parameters {}): "
          "scored against other values",
          file, id.scenario, id.scenario_digest, ours->name, a);
    }
  }
  return "";
}

JobStatus read_status(const std::string& path) {
  const Json json = read_json_file(path);
  const JsonField j(json, path);
  JobStatus s;
  s.status = j["status"].string();
  if (std::find(kJobStatuses.begin(), kJobStatuses.end(), s.status) == kJobStatuses.end()) {
    j["status"].fail(fmt::format("one of {}", fmt::join(kJobStatuses, ", ")));
  }
  s.message = j["message"].string();
  if (j.has("signal")) s.signal = j["signal"].string();
  // Older files and hand-made ones may lack what the summary does not need.
  if (j.has("engine")) s.engine = j["engine"].string();
  if (j.has("scenario")) s.scenario = j["scenario"].string();
  if (j.has("dt")) s.dt = j["dt"].positive();
  if (j.has("folder")) s.folder = j["folder"].string();
  if (j.has("wall_seconds")) s.wall_seconds = j["wall_seconds"].number();
  if (j.has("exit_code")) {
    s.exit_code = static_cast<int>(j["exit_code"].integer(0, 255));
  }
  if (j.has("external")) s.external = j["external"].boolean();
  if (s.external) {
    s.tool = j.string_or_empty("tool");
    s.tool_version = j.string_or_empty("tool_version");
    s.file = j.string_or_empty("file");
  }
  if (j.has("identity")) s.identity = read_identity(j["identity"]);
  return s;
}

}  // namespace modalbench
