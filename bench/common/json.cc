#include "bench/common/json.h"

#include <fstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/common/output_file.h"

namespace modalbench {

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

std::optional<Json> read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    return Json::parse(in);
  } catch (const Json::exception&) {
    return std::nullopt;
  }
}

namespace {

std::string csv_field(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string quoted = "\"";
    for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  }
  if (v.is_number_float()) return fmt::format("{}", v.get<double>());
  return v.dump();
}

}  // namespace

void write_csv(const std::string& path, const std::vector<std::string>& columns, const Json& rows) {
  std::string text = fmt::format("{}\n", fmt::join(columns, ","));
  for (const Json& row : rows) {
    std::vector<std::string> fields;
    for (const std::string& c : columns) fields.push_back(csv_field(row.value(c, Json(nullptr))));
    text += fmt::format("{}\n", fmt::join(fields, ","));
  }
  OutputFile out(path);
  out.write(text);
  out.commit();
}

}  // namespace modalbench
