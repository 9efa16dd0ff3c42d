// Figures of the report, drawn by gnuplot: each figure is a gnuplot script
// (plots/<id>.gp) reading CSV files the report writes (data/), drawing
// figures/<id>.png. The report folder keeps both, so a reader can restyle a
// figure and redraw it with `gnuplot plots/<id>.gp` from the report folder.
#pragma once

#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bench/report/document.h"

namespace modalbench::report {

/// A gnuplot string literal of any text: single-quoted, quotes doubled,
/// line breaks dropped. Use it with `noenhanced` where text comes from
/// results, so that '_' or '^' in a name stays a character.
std::string gp_quote(const std::string& text);

/// A CSV field of a data file gnuplot reads: NaN and infinities as empty
/// (gnuplot skips a missing value), numbers with 10 significant digits.
std::string csv_number(double v);

/// A file name part made of [A-Za-z0-9.-] only.
std::string file_id(const std::string& text);

/// How one series is drawn: its engine's colour, its variant's dash type
/// and point type. Every figure of a report draws a variant the same way.
struct SeriesStyle {
  std::string colour;  // '#rrggbb'
  std::string dash;    // a gnuplot dash type: 1 (solid) or a pattern "(a,b,...)"
  int point = 7;       // a gnuplot point type
  /// "lc rgb '#..' dt .. pt .." for a plot command.
  std::string gnuplot() const;
};

/// The colour of the engine in `slot` (the engines in the report's order):
/// a colour-blind-safe palette of kEngineColourCount colours, repeated past
/// its end (the dash types then shift, so that no two series coincide).
std::string engine_colour(std::size_t slot);
inline constexpr std::size_t kEngineColourCount = 12;
/// The dash type of the variant `index` (within its engine): 0 is solid.
std::string variant_dash(std::size_t index);
/// The point type of the variant `index` (within its engine).
int variant_point(std::size_t index);

/// A range [lo, hi] on a log axis that ends where the data end: `lo` and
/// `hi` widened by a twentieth of their span in log space (a factor of
/// 1.25 when they are equal); NaN bounds (no data) give [1, 10].
std::pair<double, double> log_range(double lo, double hi);

/// The smallest and largest finite positive values seen (for a log axis).
struct Extent {
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
  void add(double v);
  void add(const std::vector<double>& vs);
};

/// "set <axis>range [..]" of a log axis over `e` that ends where the data
/// end (log_range), at most `decades` deep below its top: a value that is
/// exact at one instant is no scale to read the others on.
std::string log_axis(char axis, Extent e, double decades);

/// A grid of panels in a multiplot figure of `width` x `height` px: a band
/// of `top` px above it (title, key) and of `bottom` below; in each cell,
/// `left` px for the y tics and label, `right` for the panel's key (none
/// when 40 or less), `cell_top` for its title and `cell_bottom` for the x
/// tics and label. Panels placed this way line up, so that shared axes can
/// be read across them.
struct Grid {
  int width, height, rows, cols;
  int top, bottom, left, right, cell_top, cell_bottom;
  /// The screen margins of panel (row, col), and its key at its right.
  std::string place(int row, int col) const;
};

/// The seconds one gnuplot run may take by default before it is killed and
/// the report fails (a figure takes gnuplot well under a second).
inline constexpr double kGnuplotTimeout = 120.0;

class Plotter {
 public:
  /// Writes into `folder` (the report being built), which has data/,
  /// plots/ and figures/ beside each other; each gnuplot run is killed after
  /// `timeout` seconds (0: no limit).
  Plotter(std::string folder, std::string gnuplot, double timeout = kGnuplotTimeout);

  /// Writes data/<name> and returns its path relative to the report folder.
  std::string data(const std::string& name, const std::string& csv);

  /// Writes plots/<id>.gp (the `body` after a preamble that sets the
  /// terminal, the output figures/<id>.png and the CSV reading) and returns
  /// the figure for the document; it is drawn by draw().
  FigureRef figure(const std::string& id, int width, int height, const std::string& title,
                   const std::string& caption, const std::string& body,
                   std::vector<std::string> data_files);

  /// Runs gnuplot on every script, two at a time, each in a process group of
  /// its own that dies with the report. Throws std::runtime_error naming the
  /// script and gnuplot's message when one fails or runs past the time-out
  /// (the others are killed then), and Interrupted (after killing them) when
  /// an InterruptGuard records SIGINT or SIGTERM.
  void draw() const;

  /// Registers an engine and its variants in the report's order; the
  /// engine's colour is its place among the engines registered, a variant's
  /// line style its place among its engine's variants.
  void add_series(const std::string& engine, const std::string& variant);
  /// The style of a variant (registered on first use when it was not).
  SeriesStyle style(const std::string& engine, const std::string& variant);
  /// The colour of an engine (registered on first use when it was not).
  std::string colour(const std::string& engine);

  /// Every figure drawn, relative to the report folder.
  const std::vector<std::string>& scripts() const { return scripts_; }

 private:
  std::string folder_;
  std::string gnuplot_;
  double timeout_;
  std::vector<std::string> scripts_;
  std::vector<std::string> engines_;  // in the order registered
  std::map<std::string, std::vector<std::string>> variants_;
};

}  // namespace modalbench::report
