#include "bench/score/score.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <new>
#include <tuple>
#include <unordered_set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.h"
#include "core/input_file.h"
#include "core/names.h"
#include "core/parse.h"
#include "engines/registry.h"

namespace modalbench::score {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string::size_type start = 0;
  for (;;) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// The rule of every name (core/names.h), at most 64 bytes: a tool or
// variant name becomes part of a job folder's name.
constexpr std::size_t kMaxName = 64;
bool valid_name(const std::string& name) { return is_name(name) && name.size() <= kMaxName; }

// Whether `name` is an engine's this build runs: a tool never takes one.
bool engine_named(const std::string& name) {
  const auto engines = registered_engines();
  return std::any_of(engines.begin(), engines.end(),
                     [&](const Engine* e) { return e->name == name; });
}

// `text` with each run of characters the naming rule refuses as one '-',
// without a '-' or '.' at either end (a name never starts a hidden folder),
// at most kMaxName characters; "" when nothing is left.
std::string name_from(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const bool allowed = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                         (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
    if (allowed) {
      out += c;
    } else if (!out.empty() && out.back() != '-') {
      out += '-';
    }
  }
  if (out.size() > kMaxName) out.resize(kMaxName);
  const auto first = out.find_first_not_of("-.");
  if (first == std::string::npos) return "";
  out = out.substr(first, out.find_last_not_of("-.") - first + 1);
  return valid_name(out) ? out : "";
}

// One state value as a cell names it.
double coordinate(const PlanarState& s, std::size_t i) {
  switch (i) {
    case 0:
      return s.theta;
    case 1:
      return s.x;
    case 2:
      return s.thetadot;
    default:
      return s.xdot;
  }
}

constexpr const char* kUnits[4] = {"rad", "m", "rad/s", "m/s"};

// Whether a value is within the tolerance of the scenario's initial state:
// 1e-6 of its size plus 1e-12 (six significant digits).
bool near_initial(double v, double v0) { return std::abs(v - v0) <= 1e-6 * std::abs(v0) + 1e-12; }

}  // namespace

namespace {

// Removes a line's trailing carriage return; whether the line holds nothing
// but blanks.
bool blank_line(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return trim(line).empty();
}

// The header's `#` lines, then the column names. `number` counts the lines
// read.
void read_header(InputFile& in, const std::string& where, TrajectoryFile& f, std::size_t& number) {
  std::string line;
  std::vector<std::pair<std::size_t, std::string>> hash_lines;
  bool have_columns = false;
  while (in.next_line(line)) {
    number = in.line_number();
    if (blank_line(line)) continue;
    if (line[0] == '#') {
      hash_lines.emplace_back(number, line);
      continue;
    }
    f.columns = split(line);
    have_columns = true;
    break;
  }
  f.header = read_trajectory_header(hash_lines, where);
  if (!have_columns) {
    throw InputError(
        fmt::format("{}: no column header: the first line that is not a # line must "
                    "name the columns, {}",
                    where, fmt::join(kRequiredColumns, ",")));
  }
}

// The position of each required column, each column named once.
std::array<std::size_t, 5> check_columns(const TrajectoryFile& f, const std::string& where,
                                         std::size_t header_number) {
  std::array<std::size_t, 5> index{};
  for (std::size_t c = 0; c < 5; ++c) {
    const auto it = std::find(f.columns.begin(), f.columns.end(), kRequiredColumns[c]);
    if (it == f.columns.end()) {
      throw InputError(
          fmt::format("{}: line {}: missing column '{}' (the columns are {}; required {})", where,
                      header_number, kRequiredColumns[c],
                      printable(fmt::format("{}", fmt::join(f.columns, ","))),
                      fmt::join(kRequiredColumns, ",")));
    }
    index[c] = static_cast<std::size_t>(it - f.columns.begin());
  }
  // Each name against those before it, in a hash set: linear in the
  // number of columns, however many a file has.
  std::unordered_set<std::string_view> seen;
  seen.reserve(f.columns.size());
  for (const std::string& c : f.columns) {
    if (!seen.insert(c).second) {
      throw InputError(
          fmt::format("{}: line {}: column '{}' named twice", where, header_number, printable(c)));
    }
  }
  return index;
}

// The rows after the column header: numbers in every required column, the
// times finite and increasing.
void read_rows(InputFile& in, const std::string& where, const std::array<std::size_t, 5>& index,
               std::size_t header_number, TrajectoryFile& f, std::size_t& number) {
  std::string line;
  while (in.next_line(line)) {
    number = in.line_number();
    if (blank_line(line)) continue;
    const std::vector<std::string> fields = split(line);
    if (fields.size() != f.columns.size()) {
      throw InputError(fmt::format("{}: line {}: {} fields, the column header (line {}) has {}",
                                   where, number, fields.size(), header_number, f.columns.size()));
    }
    double v[5];
    for (std::size_t c = 0; c < 5; ++c) {
      const std::string& text = fields[index[c]];
      const std::optional<double> x = text.empty() ? std::nullopt : parse_number(text);
      if (!x) {
        throw InputError(fmt::format("{}: line {}, column {} '{}': '{}' is not a number", where,
                                     number, index[c] + 1, kRequiredColumns[c],
                                     printable(text, 40)));
      }
      v[c] = *x;
    }
    if (!std::isfinite(v[0])) {
      throw InputError(fmt::format("{}: line {}, column {} 't': {} is not a finite time", where,
                                   number, index[0] + 1, v[0]));
    }
    if (!f.t.empty() && !(v[0] > f.t.back())) {
      throw InputError(fmt::format(
          "{}: line {}, column {} 't': t = {} s does not increase (line {} has t = {} s): the "
          "rows must be in time order, one per time",
          where, number, index[0] + 1, v[0], f.lines.back(), f.t.back()));
    }
    f.t.push_back(v[0]);
    f.q.push_back({v[1], v[2], v[3], v[4]});
    f.lines.push_back(number);
  }
  if (f.t.empty()) {
    throw InputError(
        fmt::format("{}: no rows after the column header (line {})", where, header_number));
  }
}

}  // namespace

TrajectoryFile read_trajectory_file(const std::string& path) {
  const std::string where = printable(path);
  // Read as every input is (core/input_file.h): a FIFO, a device or a
  // folder is refused without waiting, a file past the cap at once.
  InputFile in(path, input_kinds::kTrajectory, "--trajectory " + where);
  TrajectoryFile f;
  f.path = path;
  std::size_t number = 0;
  try {
    read_header(in, where, f, number);
    const std::size_t header_number = number;
    const std::array<std::size_t, 5> index = check_columns(f, where, header_number);
    read_rows(in, where, index, header_number, f, number);
  } catch (const std::bad_alloc&) {
    throw InputError(
        fmt::format("{}: line {}: not enough memory to hold the trajectory read so "
                    "far ({} rows)",
                    where, number, f.t.size()));
  }
  return f;
}

namespace {}  // namespace

std::string suggested_name(const std::string& tool, const std::string& variant,
                           const std::string& version) {
  std::string t = name_from(tool);
  if (t.empty()) t = "external";
  if (engine_named(t)) {
    const std::string v = name_from(version);
    t = name_from(t + "-" + (v.empty() || v == "unknown" ? "external" : v));
    // Cut to kMaxName, the version may be all that is left after the tool's name.
    if (engine_named(t)) t += "-external";
  }
  std::string v = name_from(variant);
  if (v.empty()) v = "default";
  return t + ":" + v;
}

namespace {

std::string version_text(const TrajectoryHeader& h) {
  return h.version ? h.version->value : "unknown";
}

// Tool and variant: --name, else the header's tool and variant; never the
// name of an engine this build runs.
void name_tool(Scored& out, const TrajectoryFile& f, const ScoreSettings& settings,
               const std::string& where) {
  std::string name_source = "--name";
  if (settings.name) {
    const auto colon = settings.name->find(':');
    out.tool = settings.name->substr(0, colon);
    out.variant = colon == std::string::npos ? "" : settings.name->substr(colon + 1);
    if (colon == std::string::npos || !valid_name(out.tool) || !valid_name(out.variant)) {
      throw InputError(
          fmt::format("--name {}: must be TOOL:VARIANT, each {}, at most 64 characters",
                      printable(*settings.name), kNameRule));
    }
  } else {
    const TrajectoryHeader& h = f.header;
    out.tool = h.tool ? h.tool->value : "external";
    out.variant = h.variant ? h.variant->value : "default";
    for (const auto& [key, entry, v] :
         {std::tuple{"tool", &h.tool, &out.tool}, {"variant", &h.variant, &out.variant}}) {
      if (!valid_name(*v)) {
        throw InputError(fmt::format(
            "{}: line {}: header '{}' is '{}': must be {}, at most 64 characters (or give "
            "--name TOOL:VARIANT, e.g. --name {})",
            where, *entry ? (*entry)->line : 0, key, printable(*v), kNameRule,
            suggested_name(out.tool, out.variant, version_text(f.header))));
      }
    }
    name_source = h.tool ? fmt::format("{} line {}", where, h.tool->line) : "the default name";
  }
  out.tool_version = version_text(f.header);
  if (engine_named(out.tool)) {
    throw InputError(fmt::format(
        "{}: tool '{}' is the name of an engine this modalbench runs itself: name the external "
        "tool otherwise, so that the report keeps them apart (e.g. --name {})",
        name_source, out.tool, suggested_name(out.tool, out.variant, out.tool_version)));
  }
}

// The scenario: --scenario, else the header's; its dt --dt, else the
// header's, else the interval of the first two rows.
Scenario file_scenario(const TrajectoryFile& f, const ScoreSettings& settings,
                       const std::string& where) {
  const std::optional<HeaderEntry>& header_scenario = f.header.scenario;
  if (!settings.scenario && !header_scenario) {
    throw InputError(
        fmt::format("{}: names no scenario (no '# scenario:' line): give --scenario", where));
  }
  std::vector<Override> overrides = settings.overrides;
  const std::optional<HeaderEntry>& header_dt = f.header.dt;
  if (settings.dt) {
    overrides.push_back({"dt", *settings.dt, "--dt"});
    if (header_dt) {
      const auto a = parse_number(*settings.dt);
      const auto b = parse_number(header_dt->value);
      if (a && b && std::abs(*a - *b) > 1e-12 * std::abs(*a)) {
        throw InputError(fmt::format("{}: line {}: header dt {} s disagrees with --dt {} s", where,
                                     header_dt->line, printable(header_dt->value), *settings.dt));
      }
    }
  } else if (header_dt) {
    overrides.push_back(
        {"dt", header_dt->value, fmt::format("dt ({} line {})", where, header_dt->line)});
  } else if (f.t.size() >= 2) {
    overrides.push_back(
        {"dt", fmt::format("{}", f.t[1] - f.t[0]),
         fmt::format("dt (the interval of {} lines {}-{})", where, f.lines[0], f.lines[1])});
  }
  const Scenario s =
      find_scenario(settings.scenario ? *settings.scenario : header_scenario->value, overrides);
  if (settings.scenario && header_scenario && header_scenario->value != s.name &&
      header_scenario->value != *settings.scenario) {
    throw InputError(fmt::format("{}: line {}: header scenario '{}' is not --scenario {} ('{}')",
                                 where, header_scenario->line, printable(header_scenario->value),
                                 printable(*settings.scenario), s.name));
  }
  const std::int64_t planned = s.steps(s.dt);
  if (planned > limits::kMaxSteps) {
    throw InputError(
        fmt::format("scenario '{}': {} s at dt {} s is {} steps, more than the {} a "
                    "score keeps in memory",
                    s.name, s.duration, s.dt, planned, limits::kMaxSteps));
  }
  return s;
}

// The first row: the scenario's initial state at t = 0.
void check_first_row(const TrajectoryFile& f, const Scenario& s, const std::string& where) {
  const PlanarState s0 = s.initial_state();
  if (std::abs(f.t[0]) > 1e-9 * s.dt) {
    throw InputError(
        fmt::format("{}: line {}, column 't': the first row is at t = {} s: it must "
                    "be the initial state, at t = 0",
                    where, f.lines[0], f.t[0]));
  }
  for (std::size_t c = 0; c < 4; ++c) {
    const double v = coordinate(f.q[0], c);
    const double v0 = coordinate(s0, c);
    if (!near_initial(v, v0)) {
      throw InputError(fmt::format(
          "{}: line {}, column '{}': the first row's {} {} {} is not scenario '{}''s initial "
          "state, {:.12g} {} (allowed: within 1e-6 of its size plus 1e-12)",
          where, f.lines[0], kRequiredColumns[c + 1], kRequiredColumns[c + 1], v, kUnits[c], s.name,
          v0, kUnits[c]));
    }
  }
}

// The step of dt that row k is at, which must be a whole number of steps.
std::int64_t step_index(const TrajectoryFile& f, std::size_t k, double dt,
                        const std::string& where) {
  const double tol_abs = 1e-6 * dt;
  const double j = std::round(f.t[k] / dt);
  if (std::abs(f.t[k] - j * dt) > std::max(tol_abs, 1e-12 * f.t[k])) {
    throw InputError(fmt::format(
        "{}: line {}, column 't': t = {} s is not a whole number of steps of dt = {} s (nearest "
        "{} steps, {} s): the rows must be every step or every Nth step of dt",
        where, f.lines[k], f.t[k], dt, j, j * dt));
  }
  return static_cast<std::int64_t>(j);
}

struct Sampling {
  std::int64_t every = 1;      // steps of dt between rows
  std::int64_t last_step = 0;  // the step of the last row
};

// The sampling: every step of dt, or every Nth, the last row possibly at
// the scenario's end between two samples. `dt_given` says whether the
// header or --dt named dt (then the times disagree with it).
Sampling sampling(const TrajectoryFile& f, const Scenario& s, bool dt_given,
                  const std::string& where) {
  const double dt = s.dt;
  const std::int64_t planned = s.steps(dt);
  Sampling out;
  if (f.t.size() < 2) return out;
  const std::int64_t every = step_index(f, 1, dt, where);
  if (every < 1) {
    throw InputError(
        fmt::format("{}: line {}, column 't': t = {} s is less than one step of dt "
                    "= {} s after the first row",
                    where, f.lines[1], f.t[1], dt));
  }
  out.every = every;
  for (std::size_t k = 1; k < f.t.size(); ++k) {
    const std::int64_t j = step_index(f, k, dt, where);
    const std::int64_t expected = static_cast<std::int64_t>(k) * every;
    const bool last = k + 1 == f.t.size();
    if (j > planned) {
      throw InputError(fmt::format(
          "{}: line {}, column 't': t = {} s is past scenario '{}''s duration, {} s ({} steps of "
          "{} s): score a file against the scenario it ran (--set duration=...)",
          where, f.lines[k], f.t[k], s.name, s.duration, planned, dt));
    }
    if (j != expected && !(last && j == planned && j > expected - every)) {
      throw InputError(fmt::format(
          "{}: line {}, column 't': t = {} s is step {} of dt = {} s where the rows so far are "
          "every {} steps (step {} expected){}",
          where, f.lines[k], f.t[k], j, dt, every, expected,
          dt_given ? ": the times disagree with dt" : ""));
    }
    out.last_step = j;
  }
  return out;
}

// The first divergent row, which ends the trajectory as it ends a run
// (f.t.size() when none). A value that is not finite must not be followed
// by finite rows: a damaged file, not a blow-up.
std::size_t divergence_row(const TrajectoryFile& f, const std::string& where) {
  for (std::size_t k = 0; k < f.t.size(); ++k) {
    if (!divergent(f.q[k])) continue;
    for (std::size_t c = 0; c < 4; ++c) {
      if (std::isfinite(coordinate(f.q[k], c))) continue;
      for (std::size_t later = k + 1; later < f.t.size(); ++later) {
        if (!divergent(f.q[later])) {
          throw InputError(fmt::format(
              "{}: line {}, column '{}': {} amid finite rows (line {} is finite again): a "
              "trajectory that diverged stays divergent; a value that is not a number is a "
              "damaged file",
              where, f.lines[k], kRequiredColumns[c + 1], coordinate(f.q[k], c), f.lines[later]));
        }
      }
    }
    return k;
  }
  return f.t.size();
}

// The run result of the rows up to `end`, with its status, measured.
void measure_rows(Scored& out, const TrajectoryFile& f, const Scenario& s, std::size_t end,
                  const Sampling& sampled) {
  const double dt = s.dt;
  const std::int64_t planned = s.steps(dt);
  RunResult& r = out.result;
  r.engine = out.tool;
  r.variant = out.variant;
  r.scenario = s;
  r.dt = dt;
  r.planned_steps = planned;
  r.engine_info = {{"engine_version", out.tool_version}, {"source", "external trajectory file"}};
  r.trajectory.t.assign(f.t.begin(), f.t.begin() + static_cast<std::ptrdiff_t>(end));
  r.trajectory.q.assign(f.q.begin(), f.q.begin() + static_cast<std::ptrdiff_t>(end));
  if (end < f.t.size()) {
    r.diverged = true;
    r.diverged_at = f.t[end];
    r.steps = std::llround(f.t[end] / dt);
    out.status = "diverged";
    out.status_text = fmt::format("diverged at t = {} s (line {})", f.t[end], f.lines[end]);
  } else {
    r.steps = sampled.last_step;
    out.truncated = sampled.last_step < planned;
    out.status = out.truncated ? "truncated" : "ok";
    out.status_text = out.truncated ? fmt::format(
                                          "truncated: ends at t = {} s, before the scenario's {} s "
                                          "({} of {} steps)",
                                          f.t.back(), static_cast<double>(planned) * dt,
                                          sampled.last_step, planned)
                                    : "ok";
  }
  // Every step to the end at k dt: the references `run` would build, so
  // that an every-step file scores exactly as a run of the same states.
  std::shared_ptr<const References> nominal;
  if (sampled.every == 1 && !r.diverged && !out.truncated) nominal = References::make(s, dt);
  measure(r, nominal);
}

}  // namespace

Scored score_file(const std::string& path, const ScoreSettings& settings) {
  const TrajectoryFile f = read_trajectory_file(path);
  const std::string where = printable(path);
  Scored out;
  out.file = path;
  out.rows = f.t.size();
  out.header = f.header.fields();
  name_tool(out, f, settings, where);
  const TrajectoryHeader& h = f.header;
  if (h.precision) out.precision = h.precision->value;
  if (h.scheme) out.scheme = h.scheme->value;
  out.nominal_order = h.order;
  const Scenario s = file_scenario(f, settings, where);
  check_first_row(f, s, where);
  const bool dt_given = f.header.dt || settings.dt;
  const Sampling sampled = sampling(f, s, dt_given, where);
  out.sample_every = sampled.every;
  const std::size_t end = divergence_row(f, where);
  measure_rows(out, f, s, end, sampled);
  return out;
}

}  // namespace modalbench::score
