#include "bench/report/plot.h"

#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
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

Plotter::Plotter(std::string folder, std::string gnuplot)
    : folder_(std::move(folder)), gnuplot_(std::move(gnuplot)) {}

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
  return spawn_logged(gnuplot, {gnuplot, script}, log, {.working_dir = folder, .own_group = false},
                      fmt::format("gnuplot ({})", gnuplot));
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

void Plotter::draw() const {
  const fs::path logs = fs::path(folder_) / "plots";
  std::map<pid_t, std::string> running;
  std::size_t next = 0;
  auto wait_one = [&] {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    const auto it = running.find(pid);
    if (it == running.end()) return;
    const std::string script = it->second;
    running.erase(it);
    const fs::path log = logs / (fs::path(script).stem().string() + ".log");
    const std::string message = read_all(log);
    fs::remove(log);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      for (const auto& [child, s] : running) ::waitpid(child, nullptr, 0);
      std::string last = message;
      while (!last.empty() && last.back() == '\n') last.pop_back();
      if (const auto nl = last.rfind('\n'); nl != std::string::npos) last = last.substr(nl + 1);
      throw std::runtime_error(fmt::format("gnuplot failed on {}: {}", script, last));
    }
  };
  while (next < scripts_.size() || !running.empty()) {
    if (next < scripts_.size() && running.size() < 2) {
      const std::string& script = scripts_[next++];
      const fs::path log = logs / (fs::path(script).stem().string() + ".log");
      running[spawn_gnuplot(gnuplot_, folder_, script, log.string())] = script;
      continue;
    }
    wait_one();
  }
}

}  // namespace modalbench::report
