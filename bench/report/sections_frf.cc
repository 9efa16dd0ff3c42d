// The report's frequency response section, from `modalbench frf` results
// folders (`modalbench report --frf DIR...`): Bode plots of each variant
// beside the exact receptance and the nonlinear reference, and a table of
// the resonance peaks' frequency shifts and height errors.
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "bench/records/frf.h"
#include "bench/report/plot.h"
#include "bench/report/sections.h"
#include "core/error.h"

namespace modalbench::report {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  return out;
}

double cell_number(const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    return used == text.size() ? v : kNaN;
  } catch (const std::exception&) {
    return kNaN;
  }
}

std::size_t column(const FrfResult& f, const std::string& name) {
  for (std::size_t i = 0; i < f.columns.size(); ++i) {
    if (f.columns[i] == name) return i;
  }
  throw InputError(fmt::format("{}/frf.csv: has no column '{}'", f.folder, name));
}

// The forcing amplitude the peaks are relative to: F0, or T0 when F0 is 0.
double forcing_amplitude(const FrfResult& f) {
  const Parameters& p = f.info.parameters;
  return std::isfinite(p.F0) && p.F0 != 0.0 ? std::abs(p.F0) : std::abs(p.T0);
}

}  // namespace

std::string FrfResult::variant() const { return info.full_name(); }

FrfResult read_frf(const std::string& folder) {
  FrfResult f;
  f.folder = folder;
  const std::string json_path = folder + "/frf.json";
  try {
    f.info = read_frf_record(json_path);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("--frf {}: {}", folder, e.what()));
  }
  const std::string csv_path = folder + "/frf.csv";
  std::ifstream in(csv_path);
  std::string line;
  if (!in || !std::getline(in, line)) {
    throw InputError(fmt::format("{}: is missing or empty", csv_path));
  }
  f.columns = split(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    for (const std::string& c : split(line)) row.push_back(cell_number(c));
    if (row.size() != f.columns.size()) {
      throw InputError(fmt::format("{}: a row has {} fields where the header has {}", csv_path,
                                   row.size(), f.columns.size()));
    }
    f.rows.push_back(std::move(row));
  }
  for (const char* c : {"omega", "theta_amp", "theta_phase", "theta_amp_lin", "theta_phase_lin",
                        "theta_amp_ref", "theta_phase_ref"}) {
    column(f, c);  // throws naming a missing column
  }
  if (!(forcing_amplitude(f) > 0.0)) {
    throw InputError(fmt::format("{}: parameters F0 and T0 are both 0 or missing", json_path));
  }
  return f;
}

void frf_section(Document& doc, const std::vector<FrfResult>& frfs, Plotter& plot) {
  doc.heading(2, "Frequency response", "frf");
  if (frfs.empty()) {
    doc.paragraph(
        "No frequency response was given (modalbench frf, then modalbench report --frf DIR; "
        "scripts/report.sh runs one variant of every engine).");
    return;
  }
  const FrfResult& first = frfs.front();
  doc.paragraph(fmt::format(
      "modalbench frf drives each variant at every forcing frequency of a grid until its "
      "response is periodic and fits the amplitude and phase of theta at Omega over whole "
      "periods; the same fit on the nonlinear reference, and the exact steady state of the "
      "linearised system from its receptance H(Omega). Amplitudes are per unit of the forcing "
      "({}), phases relative to the forcing's sin(Omega t).",
      first.info.peak_of));

  std::vector<std::string> data_files, mag_curves, phase_curves;
  for (std::size_t i = 0; i < frfs.size(); ++i) {
    const FrfResult& f = frfs[i];
    const double scale = forcing_amplitude(f);
    const std::size_t w = column(f, "omega"), a = column(f, "theta_amp"),
                      ph = column(f, "theta_phase"), al = column(f, "theta_amp_lin"),
                      pl = column(f, "theta_phase_lin"), ar = column(f, "theta_amp_ref"),
                      pr = column(f, "theta_phase_ref");
    std::ostringstream csv;
    csv << "omega,amp,phase,amp_lin,phase_lin,amp_ref,phase_ref\n";
    for (const auto& r : f.rows) {
      csv << csv_number(r[w]) << ',' << csv_number(r[a] / scale) << ',' << csv_number(r[ph]) << ','
          << csv_number(r[al] / scale) << ',' << csv_number(r[pl]) << ','
          << csv_number(r[ar] / scale) << ',' << csv_number(r[pr]) << '\n';
    }
    const std::string file =
        plot.data(fmt::format("frf-{}-{}.csv", i + 1, file_id(f.variant())), csv.str());
    data_files.push_back(file);
    const std::string title = gp_quote(fmt::format("{} (dt {})", f.variant(), f.info.dt));
    mag_curves.push_back(
        fmt::format("'{}' using 1:2 with points pt 7 ps 0.6 title {}", file, title));
    phase_curves.push_back(
        fmt::format("'{}' using 1:3 with points pt 7 ps 0.6 title {}", file, title));
    if (i == 0) {
      mag_curves.push_back(
          fmt::format("'{}' using 1:4 with lines lw 2 lc 'black' title 'exact, H(Omega)'", file));
      mag_curves.push_back(fmt::format(
          "'{}' using 1:6 with lines dt 2 lc 'gray40' title 'nonlinear reference'", file));
      phase_curves.push_back(
          fmt::format("'{}' using 1:5 with lines lw 2 lc 'black' title 'exact, H(Omega)'", file));
      phase_curves.push_back(fmt::format(
          "'{}' using 1:7 with lines dt 2 lc 'gray40' title 'nonlinear reference'", file));
    }
  }
  const std::string axes =
      "set logscale x\nset xlabel 'Omega (rad/s)'\nset key outside right noenhanced\n";
  doc.figure(plot.figure(
      "bode-magnitude", 1100, 550, "Bode plot: |theta| per unit forcing",
      "The steady-state amplitude of theta per unit of the forcing against the forcing "
      "frequency (log axes): each variant's fitted points, the exact receptance (line) and the "
      "nonlinear reference (dashed).",
      axes + "set logscale y\nset ylabel '|theta| / forcing'\nplot " +
          fmt::format("{}\n", fmt::join(mag_curves, ", \\\n     ")),
      data_files));
  doc.figure(plot.figure(
      "bode-phase", 1100, 450, "Bode plot: phase of theta",
      "The phase of theta relative to the forcing's sin(Omega t), rad, against the forcing "
      "frequency (log axis).",
      axes + "set ylabel 'phase (rad)'\nset yrange [-3.3:3.3]\nplot " +
          fmt::format("{}\n", fmt::join(phase_curves, ", \\\n     ")),
      data_files));

  Table t{{"variant", "dt (s)", "mode", "exact peak (rad/s)", "variant's shift", "height error",
           "reference's shift", "reference's height error", "grid's own shift"},
          {}};
  std::vector<std::string> findings;
  for (const FrfResult& f : frfs) {
    for (const FrfModePeaks& peak : f.info.peaks) {
      t.rows.push_back({f.variant(), number(sig(f.info.dt, 3)), number(sig(peak.mode, 1)),
                        number(sig(peak.exact.omega, 8)), number(sci(peak.engine_shift)),
                        number(sci(peak.engine_height_error)), number(sci(peak.reference_shift)),
                        number(sci(peak.reference_height_error)), number(sci(peak.grid_shift))});
      const double shift = peak.engine_shift, reference = peak.reference_shift;
      const double height = peak.engine_height_error,
                   reference_height = peak.reference_height_error;
      if (std::isfinite(shift) && std::isfinite(reference)) {
        // Engine and reference are sampled on the same grid and refined the
        // same way: their difference is the variant's own.
        findings.push_back(fmt::format(
            "{} at dt {} s: mode {}'s resonance peak is {} off the nonlinear reference's in "
            "frequency and {} in height (relative; the reference's own peak is {} and {} off "
            "the exact linear one: the nonlinearity at this forcing, and the grid's "
            "resolution, {}).",
            f.variant(), f.info.dt, sig(peak.mode, 1), sci((1.0 + shift) / (1.0 + reference) - 1.0),
            sci((1.0 + height) / (1.0 + reference_height) - 1.0), sci(reference),
            sci(reference_height), sci(peak.grid_shift)));
      }
    }
  }
  doc.table(
      "Resonance peaks: frequency shift and height error relative to the exact receptance's "
      "(relative)",
      std::move(t));
  if (!findings.empty()) doc.list(findings);
}

}  // namespace modalbench::report
