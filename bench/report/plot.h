// Figures of the report, drawn by gnuplot: each figure is a gnuplot script
// (plots/<id>.gp) reading CSV files the report writes (data/), drawing
// figures/<id>.png. The report folder keeps both, so a reader can restyle a
// figure and redraw it with `gnuplot plots/<id>.gp` from the report folder.
#pragma once

#include <string>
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

class Plotter {
 public:
  /// Writes into `folder` (the report being built), which has data/,
  /// plots/ and figures/ beside each other.
  Plotter(std::string folder, std::string gnuplot);

  /// Writes data/<name> and returns its path relative to the report folder.
  std::string data(const std::string& name, const std::string& csv);

  /// Writes plots/<id>.gp (the `body` after a preamble that sets the
  /// terminal, the output figures/<id>.png and the CSV reading) and returns
  /// the figure for the document; it is drawn by draw().
  FigureRef figure(const std::string& id, int width, int height, const std::string& title,
                   const std::string& caption, const std::string& body,
                   std::vector<std::string> data_files);

  /// Runs gnuplot on every script, two at a time. Throws std::runtime_error
  /// naming the script and gnuplot's message when one fails.
  void draw() const;

  /// Every figure drawn, relative to the report folder.
  const std::vector<std::string>& scripts() const { return scripts_; }

 private:
  std::string folder_;
  std::string gnuplot_;
  std::vector<std::string> scripts_;
};

}  // namespace modalbench::report
