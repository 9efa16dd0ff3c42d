#include "bench/records/json.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bench/common/output_file.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/parse.h"

namespace modalbench {

Json parameters_json(const Scenario& s) { return parameters_json(s.parameters, s.initial); }

namespace {

// The initial conditions' values of "parameters", after the parameters'
// (core's kParameterMembers).
struct InitialField {
  const char* name;
  double InitialConditions::*initial;
};

constexpr InitialField kInitialFields[] = {
    {"theta0_deg", &InitialConditions::theta0_deg},
    {"x0", &InitialConditions::x0},
    {"thetadot0", &InitialConditions::thetadot0},
    {"xdot0", &InitialConditions::xdot0},
};

// The ball joint's initial conditions (docs/model.md, section 10): written
// with "joint": "ball" only, so that a planar record is what it always was.
constexpr InitialField kBallInitialFields[] = {
    {"phi0_deg", &InitialConditions::phi0_deg},
    {"phidot0", &InitialConditions::phidot0},
};

constexpr const char* kJointNames[] = {"hinge", "ball"};

}  // namespace

std::vector<std::pair<const char*, double>> parameter_values(const Parameters& p,
                                                             const InitialConditions& initial) {
  std::vector<std::pair<const char*, double>> out;
  for (const ParameterMember& m : kParameterMembers) out.emplace_back(m.name, p.*m.member);
  for (const InitialField& f : kInitialFields) out.emplace_back(f.name, initial.*f.initial);
  out.emplace_back("joint", p.joint == Joint::kBall ? 1.0 : 0.0);
  for (const InitialField& f : kBallInitialFields) out.emplace_back(f.name, initial.*f.initial);
  return out;
}

void read_parameters(const JsonField& j, Parameters& p, InitialConditions& initial,
                     std::optional<double> absent) {
  for (const ParameterMember& m : kParameterMembers) {
    double& value = p.*m.member;
    if (!m.damping_or_forcing) {
      value = j[m.name].number();
    } else if (j.has(m.name)) {
      value = j[m.name].number_or_null().get<double>();  // may be absent or null
    } else if (absent) {
      value = *absent;
    }
  }
  for (const InitialField& f : kInitialFields) initial.*f.initial = j[f.name].number();
  p.joint = Joint::kHinge;
  if (j.has("joint")) {
    const std::string joint = j["joint"].string();
    if (joint == kJointNames[1]) {
      p.joint = Joint::kBall;
    } else if (joint != kJointNames[0]) {
      j["joint"].fail("\"hinge\" or \"ball\"");
    }
  }
  for (const InitialField& f : kBallInitialFields) {
    initial.*f.initial = p.joint == Joint::kBall && j.has(f.name) ? j[f.name].number() : 0.0;
  }
}

Json parameters_json(const Parameters& p, const InitialConditions& initial) {
  Json j = Json::object();
  for (const ParameterMember& m : kParameterMembers) j[m.name] = p.*m.member;
  for (const InitialField& f : kInitialFields) j[f.name] = initial.*f.initial;
  if (p.joint == Joint::kBall) {
    j["joint"] = kJointNames[1];
    for (const InitialField& f : kBallInitialFields) j[f.name] = initial.*f.initial;
  }
  return j;
}

Json per_coordinate_json(const PerCoordinate& v, const Parameters& p) {
  const std::vector<std::string> names = value_names(p);
  Json out = Json::object();
  for (std::size_t c = 0; c < v.size() && c < names.size(); ++c) out[names[c]] = v[c];
  return out;
}

Json pair_json(const Eigen::Vector2d& v) { return Json::array({v(0), v(1)}); }

void write_json(const std::string& path, const Json& j) {
  OutputFile out(path);
  out.write(j.dump(2) + "\n");
  out.commit();
}

namespace {

// Where `text` first nests deeper than kMaxJsonDepth arrays and objects, or
// npos: one pass over the bytes, strings skipped.
std::size_t too_deep_at(std::string_view text) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return i;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::string_view::npos;
}

}  // namespace

Json parse_json_text(const std::string& text, const std::string& label) {
  // nlohmann's parser keeps its own stack, but copying, comparing and
  // writing a value recurse: a file nested past any record's shape is
  // refused before it is parsed.
  if (const std::size_t at = too_deep_at(text); at != std::string_view::npos) {
    const TextPosition p = position_of(text, at);
    throw InputError(fmt::format(
        "{}: line {}, column {}: arrays and objects nested more than {} deep (no record is)", label,
        p.line, p.column, kMaxJsonDepth));
  }
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    // nlohmann's message names the byte; the file is ours to name.
    std::string why = e.what();
    if (const auto at = why.find("] "); at != std::string::npos) why = why.substr(at + 2);
    throw InputError(fmt::format("{}: is not JSON ({})", label, printable(why)));
  } catch (const std::bad_alloc&) {
    throw InputError(
        fmt::format("{}: not enough memory to parse its {} bytes of JSON", label, text.size()));
  }
}

std::optional<Json> read_json(const std::string& path) {
  try {
    return read_json_file(path);
  } catch (const InputError&) {
    return std::nullopt;
  }
}

Json read_json_file(const std::string& path) {
  return parse_json_text(read_input_file(path, input_kinds::kRecord), printable(path));
}

JsonField::JsonField(const Json& j, std::string file, std::string field)
    : j_(j), file_(std::move(file)), field_(std::move(field)) {}

void JsonField::fail(const std::string& allowed) const {
  // Text that is not UTF-8 is shown replaced, not thrown on.
  std::string value = j_.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (value.size() > 40) value = value.substr(0, 37) + "...";
  value = printable(value);
  throw InputError(fmt::format("{}: {} holds {}: must be {}", file_,
                               field_.empty() ? std::string("the file") : field_, value, allowed));
}

bool JsonField::has(const char* key) const {
  return j_.is_object() && j_.contains(key) && !j_[key].is_null();
}

JsonField JsonField::operator[](const char* key) const {
  if (!j_.is_object()) fail("an object");
  const std::string name = field_.empty() ? key : field_ + "." + key;
  const auto it = j_.find(key);
  if (it == j_.end()) {
    throw InputError(fmt::format("{}: {} is missing", file_, name));
  }
  return JsonField(*it, file_, name);
}

JsonField JsonField::element(std::size_t i) const {
  if (!j_.is_array() || i >= j_.size()) fail(fmt::format("a list of at least {} items", i + 1));
  return JsonField(j_[i], file_, fmt::format("{}[{}]", field_, i));
}

std::size_t JsonField::size() const {
  if (!j_.is_array()) fail("a list");
  return j_.size();
}

std::string JsonField::string() const {
  if (!j_.is_string()) fail("text");
  return j_.get<std::string>();
}

double JsonField::number() const {
  if (!j_.is_number()) fail("a number");
  return j_.get<double>();
}

double JsonField::number_or_nan(const char* key) const {
  return has(key) ? (*this)[key].number() : std::numeric_limits<double>::quiet_NaN();
}

std::optional<double> JsonField::optional_number(const char* key) const {
  if (!has(key)) return std::nullopt;
  return (*this)[key].number();
}

std::string JsonField::string_or_empty(const char* key) const {
  return has(key) ? (*this)[key].string() : std::string();
}

bool JsonField::boolean() const {
  if (!j_.is_boolean()) fail("true or false");
  return j_.get<bool>();
}

const Json& JsonField::number_or_null() const {
  if (!j_.is_number() && !j_.is_null()) fail("a number or null");
  return j_;
}

double JsonField::positive() const {
  const double v = j_.is_number() ? j_.get<double>() : 0.0;
  if (!(v > 0.0) || !std::isfinite(v)) fail("a positive number");
  return v;
}

std::int64_t JsonField::integer(std::int64_t lo, std::int64_t hi) const {
  if (!j_.is_number_integer() || j_.get<std::int64_t>() < lo || j_.get<std::int64_t>() > hi) {
    fail(fmt::format("a whole number from {} to {}", lo, hi));
  }
  return j_.get<std::int64_t>();
}

std::vector<std::string> JsonField::strings(bool non_empty) const {
  if (!j_.is_array() || (non_empty && j_.empty())) {
    fail(non_empty ? "a non-empty list of text" : "a list of text");
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < j_.size(); ++i) out.push_back(element(i).string());
  return out;
}

std::vector<double> JsonField::positives() const {
  if (!j_.is_array() || j_.empty()) fail("a non-empty list of positive numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < j_.size(); ++i) out.push_back(element(i).positive());
  return out;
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
