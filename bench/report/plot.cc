#include "bench/report/plot.h"

#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "bench/common/output_file.h"
#include "bench/common/process.h"
#include "core/input_file.h"

namespace modalbench::report {

namespace fs = std::filesystem;

std::string gp_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (c != '\n' && c != '\r') {
      out += c;
    }
  }
  return out + "'";
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  return fmt::format("{:.10g}", v);
}

std::string file_id(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '-';
    out += keep ? c : '-';
  }
  return out;
}

namespace {

// Paul Tol's colour-blind-safe "muted" and "bright" schemes, with Okabe and
// Ito's orange and blue: distinct for the common colour vision deficiencies
// and legible on white.
const char* const kPalette[kEngineColourCount] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                  "#E69F00", "#332288", "#882255", "#56B4E9",
                                                  "#999933", "#44AA99", "#AA4499", "#661100"};

// Dash patterns a reader can tell apart at a line width of 2.
const char* const kDashes[] = {
    "1",     "(10,5)",     "(2,4)", "(12,4,2,4)",        "(20,6)", "(8,4,2,4,2,4)",
    "(5,5)", "(20,5,5,5)", "(1,8)", "(14,4,2,4,2,4,2,4)"};
constexpr std::size_t kDashCount = sizeof(kDashes) / sizeof(kDashes[0]);
constexpr int kPoints[] = {7, 5, 9, 11, 13, 15, 1, 2, 3, 4, 6, 8, 10, 12, 14};
constexpr std::size_t kPointCount = sizeof(kPoints) / sizeof(kPoints[0]);

}  // namespace

std::string SeriesStyle::gnuplot() const {
  return fmt::format("lc rgb '{}' dt {} pt {}", colour, dash, point);
}

std::string engine_colour(std::size_t slot) { return kPalette[slot % kEngineColourCount]; }

std::string variant_dash(std::size_t index) {
  if (index < kDashCount) return kDashes[index];
  // Past the table, a dash of its own length: still unique to the index.
  return fmt::format("({},4,1,4)", 2 + index);
}

int variant_point(std::size_t index) { return kPoints[index % kPointCount]; }

std::pair<double, double> log_range(double lo, double hi) {
  if (!(lo > 0.0) || !(hi > 0.0) || !std::isfinite(lo) || !std::isfinite(hi)) return {1.0, 10.0};
  if (lo > hi) std::swap(lo, hi);
  const double margin = lo == hi ? 1.25 : std::pow(hi / lo, 0.05);
  return {lo / margin, hi * margin};
}

void Extent::add(double v) {
  if (!(v > 0.0) || !std::isfinite(v)) return;
  lo = std::isnan(lo) ? v : std::min(lo, v);
  hi = std::isnan(hi) ? v : std::max(hi, v);
}

void Extent::add(const std::vector<double>& vs) {
  for (double v : vs) add(v);
}

std::string log_axis(char axis, Extent e, double decades) {
  if (e.hi > 0.0) e.lo = std::max(e.lo, e.hi * std::pow(10.0, -decades));
  const auto [lo, hi] = log_range(e.lo, e.hi);
  return fmt::format("set {}range [{}:{}]\n", axis, csv_number(lo), csv_number(hi));
}

std::string Grid::place(int row, int col) const {
  const double cell_w = static_cast<double>(width) / cols;
  const double cell_h = static_cast<double>(height - top - bottom) / rows;
  const double x0 = col * cell_w, y1 = height - top - row * cell_h;  // px from the bottom
  std::string out = fmt::format(
      "set lmargin at screen {:.4f}\nset rmargin at screen {:.4f}\n"
      "set tmargin at screen {:.4f}\nset bmargin at screen {:.4f}\n",
      (x0 + left) / width, (x0 + cell_w - right) / width, (y1 - cell_top) / height,
      (y1 - cell_h + cell_bottom) / height);
  if (right > 40) {
    out += fmt::format("set key at screen {:.4f},{:.4f} left top Left reverse noenhanced\n",
                       (x0 + cell_w - right + 10) / width, (y1 - cell_top) / height);
  }
  return out;
}

void Plotter::add_series(const std::string& engine, const std::string& variant) {
  if (std::find(engines_.begin(), engines_.end(), engine) == engines_.end()) {
    engines_.push_back(engine);
  }
  std::vector<std::string>& v = variants_[engine];
  if (std::find(v.begin(), v.end(), variant) == v.end()) v.push_back(variant);
}

std::string Plotter::colour(const std::string& engine) {
  auto it = std::find(engines_.begin(), engines_.end(), engine);
  if (it == engines_.end()) {
    engines_.push_back(engine);
    it = engines_.end() - 1;
  }
  return engine_colour(static_cast<std::size_t>(it - engines_.begin()));
}

SeriesStyle Plotter::style(const std::string& engine, const std::string& variant) {
  add_series(engine, variant);
  const auto slot = static_cast<std::size_t>(std::find(engines_.begin(), engines_.end(), engine) -
                                             engines_.begin());
  const std::vector<std::string>& v = variants_[engine];
  const auto index = static_cast<std::size_t>(std::find(v.begin(), v.end(), variant) - v.begin());
  // Engines past the palette share a colour with an earlier one: their
  // variants take dash types after any engine's.
  const std::size_t dash = index + (slot / kEngineColourCount) * 16;
  return {engine_colour(slot), variant_dash(dash), variant_point(index)};
}

Plotter::Plotter(std::string folder, std::string gnuplot, double timeout)
    : folder_(std::move(folder)), gnuplot_(std::move(gnuplot)), timeout_(timeout) {}

std::string Plotter::data(const std::string& name, const std::string& csv) {
  const std::string relative = "data/" + name;
  OutputFile out((fs::path(folder_) / relative).string());
  out.write(csv);
  out.commit();
  return relative;
}

FigureRef Plotter::figure(const std::string& id, int width, int height, const std::string& title,
                          const std::string& caption, const std::string& body,
                          std::vector<std::string> data_files) {
  const std::string script = "plots/" + id + ".gp";
  const std::string image = "figures/" + id + ".png";
  const std::string text = fmt::format(
      "# {}\n"
      "# Written by `modalbench report`. To redraw {} after editing, run from the report\n"
      "# folder: gnuplot {}\n"
      "set terminal pngcairo size {},{} enhanced font 'DejaVu Sans,11' linewidth 1.2\n"
      "set output '{}'\n"
      "set datafile separator comma\n"
      "set datafile columnheaders\n"
      "set grid lc rgb '#dddddd'\n"
      "set border lc rgb '#444444'\n"
      "{}",
      title, image, script, width, height, image, body);
  OutputFile out((fs::path(folder_) / script).string());
  out.write(text);
  out.commit();
  scripts_.push_back(script);
  data_files.push_back(script);
  return {image, title, caption, std::move(data_files)};
}

namespace {

// The scripts name their files relative to the report folder.
pid_t spawn_gnuplot(const std::string& gnuplot, const std::string& folder,
                    const std::string& script, const std::string& log) {
  // A group of its own, so that a time-out or an interruption kills what it
  // started too; the report handles Ctrl-C for it.
  return spawn_logged(gnuplot, {gnuplot, script}, log, {.working_dir = folder, .own_group = true},
                      fmt::format("gnuplot ({})", gnuplot));
}

// What a failure message quotes of gnuplot's log: its last line that is not
// blank, read from the end only (input_file.h; never a FIFO waited on).
std::string read_all(const fs::path& path) { return last_log_line(path.string()); }

}  // namespace

void Plotter::draw() const {
  const fs::path logs = fs::path(folder_) / "plots";
  auto log_of = [&](const std::string& script) {
    return logs / (fs::path(script).stem().string() + ".log");
  };
  std::vector<Child> running;
  std::vector<std::string> drawing;  // the script of each running child
  try {
    std::size_t next = 0;
    while (next < scripts_.size() || !running.empty()) {
      if (next < scripts_.size() && running.size() < 2) {
        const std::string& script = scripts_[next++];
        running.push_back(
            {spawn_gnuplot(gnuplot_, folder_, script, log_of(script).string()), steady_seconds()});
        drawing.push_back(script);
        continue;
      }
      const ChildEnd end = wait_any(running, timeout_);
      const std::string script = drawing[end.index];
      running.erase(running.begin() + static_cast<long>(end.index));
      drawing.erase(drawing.begin() + static_cast<long>(end.index));
      if (end.kind == ChildEnd::Kind::kTimedOut) {
        running.clear();  // wait_any killed them all
        throw std::runtime_error(
            fmt::format("gnuplot ({}) did not finish {} within {} s: killed (set the limit with "
                        "--gnuplot-timeout)",
                        gnuplot_, script, timeout_));
      }
      const fs::path log = log_of(script);
      std::string last = read_all(log);
      fs::remove(log);
      if (end.kind == ChildEnd::Kind::kExited && end.code == 0) continue;
      while (!last.empty() && last.back() == '\n') last.pop_back();
      if (const auto nl = last.rfind('\n'); nl != std::string::npos) last = last.substr(nl + 1);
      if (end.kind == ChildEnd::Kind::kSignaled && last.empty()) {
        last = fmt::format("killed by {}", strsignal(end.code));
      }
      throw std::runtime_error(fmt::format("gnuplot failed on {}: {}", script, last));
    }
  } catch (const Interrupted&) {
    throw;  // wait_any killed them all
  } catch (...) {
    kill_children(running);
    throw;
  }
}

}  // namespace modalbench::report
