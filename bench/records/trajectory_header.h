// The header of a trajectory file another tool wrote (docs/results-format.md,
// section 1): its `# key: value` lines, read and checked in one place.
// `score` reads it; metrics.json's external.header keeps every line.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/records/metrics.h"

namespace modalbench {

/// The version of the trajectory file format; a file's `# format_version:`
/// line, when it has one, must name it.
inline constexpr int kTrajectoryFormatVersion = 1;

/// The schemes a header's `scheme` may name: VariantInfo::scheme's values,
/// spelt as a native variant's and an external engine's engine.toml.
inline constexpr const char* kTrajectorySchemes[4] = {
    "semi-implicit-euler", "semi-implicit-euler-positions-first", "explicit-runge-kutta", "other"};

/// The nominal orders a header's `nominal_order` may give: a fixed-step
/// scheme's order in dt.
inline constexpr int kMinNominalOrder = 1;
inline constexpr int kMaxNominalOrder = 8;

/// One `# key: value` line: the key, the value without its surrounding
/// blanks, and the file's line it is on (from 1), for the errors that name it.
struct HeaderEntry {
  std::string key, value;
  std::size_t line = 0;
};

struct TrajectoryHeader {
  /// Every `# key: value` line, in order: those read below and any other
  /// key, which is kept and otherwise ignored.
  std::vector<HeaderEntry> entries;

  int format_version = kTrajectoryFormatVersion;  ///< checked: this build's

  // What the file says of the tool that wrote it; none where it has no
  // such line. The tool and variant are checked by `score`, since --name
  // takes their place. Further keys describing the tool's scheme belong
  // here, each read and checked in read_trajectory_header.
  std::optional<HeaderEntry> tool, variant;
  std::optional<HeaderEntry> version;    ///< any text: the engine's own version
  std::optional<HeaderEntry> precision;  ///< checked: "double" or "float"
  std::optional<HeaderEntry> scheme;     ///< checked: one of kTrajectorySchemes
  /// Checked: a whole number from kMinNominalOrder to kMaxNominalOrder, and
  /// 1 for a semi-implicit Euler scheme, at most 4 for an explicit
  /// Runge-Kutta one (as many stages as its order).
  std::optional<HeaderEntry> nominal_order;
  std::optional<int> order;  ///< nominal_order's value

  // What it ran: each as given, for the command line to contradict or not.
  std::optional<HeaderEntry> scenario;  ///< a scenario's name or file
  std::optional<HeaderEntry> dt;        ///< s, as text: the scenario parses and checks it

  /// Every line as (key, value), as metrics.json's external.header keeps them.
  TextFields fields() const;
};

/// Whether a header line's key is of lower-case letters, digits and `_`.
bool valid_header_key(const std::string& key);

/// Reads a header from the `#` lines before a file's column header, each
/// with its line (from 1): a line `# key: value` with a valid key is an
/// entry, any other a comment. Throws InputError naming the file (`where`)
/// and the line for a key given twice, a format_version this build does
/// not read, and a precision, scheme or nominal_order that is none of the
/// values allowed or that contradict each other.
TrajectoryHeader read_trajectory_header(
    const std::vector<std::pair<std::size_t, std::string>>& lines, const std::string& where);

/// The header's lines, `# key: value\n` each, in order.
std::string trajectory_header_text(const TrajectoryHeader& h);

}  // namespace modalbench
