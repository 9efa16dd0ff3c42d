#include "bench/cli/json.h"

#include "bench/cli/output_file.h"

namespace modalbench::cli {

Json parameters_json(const Scenario& s) {
  const Parameters& p = s.parameters;
  return {{"m1", p.m1},
          {"m2", p.m2},
          {"k", p.k},
          {"L", p.L},
          {"a", p.a},
          {"g", p.g},
          {"bob_radius", p.bob_radius},
          {"theta0_deg", s.initial.theta0_deg},
          {"x0", s.initial.x0},
          {"thetadot0", s.initial.thetadot0},
          {"xdot0", s.initial.xdot0}};
}

Json per_coordinate_json(const PerCoordinate& v) {
  Json out = Json::object();
  for (std::size_t c = 0; c < v.size(); ++c) out[kCoordinateNames[c]] = v[c];
  return out;
}

Json pair_json(const Eigen::Vector2d& v) { return Json::array({v(0), v(1)}); }

void write_json(const std::string& path, const Json& j) {
  OutputFile out(path);
  out.write(j.dump(2) + "\n");
  out.commit();
}

}  // namespace modalbench::cli
