// The report's frequency response section, from `modalbench frf` results
// folders (`modalbench report --frf DIR...`): Bode plots of each variant's
// difference from the exact receptance, beside the nonlinear reference's,
// and a table of
// the resonance peaks' frequency shifts and height errors.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <fmt/format.h>

#include "bench/records/frf.h"
#include "bench/report/plot.h"
#include "bench/report/sections.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/parse.h"

namespace modalbench::report {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  for (std::size_t start = 0;;) {
    const std::size_t comma = std::min(line.find(',', start), line.size());
    out.push_back(line.substr(start, comma - start));
    if (comma == line.size()) return out;
    start = comma + 1;
  }
}

// A cell of frf.csv: a number (nan where a point failed), strictly; the
// status column is text, kept as NaN.
double cell_number(const std::string& csv_path, const std::vector<std::string>& columns,
                   std::size_t line, std::size_t c, const std::string& text) {
  if (c < columns.size() && columns[c] == "status") return kNaN;
  if (const std::optional<double> v = parse_number(text)) return *v;
  throw InputError(
      fmt::format("{}: line {}, column {} '{}': '{}' is not a number", printable(csv_path), line,
                  c + 1, c < columns.size() ? printable(columns[c], 40) : "", printable(text, 40)));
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

// Phase differences in (-pi, pi], continued along the rows without jumps
// of 2 pi (a NaN leaves the continuation where it was).
void unwrap(std::vector<double>& phase) {
  const double two_pi = 2.0 * std::numbers::pi;
  double previous = kNaN;
  for (double& p : phase) {
    if (!std::isfinite(p)) continue;
    p = std::remainder(p, two_pi);
    if (std::isfinite(previous)) p += two_pi * std::round((previous - p) / two_pi);
    previous = p;
  }
}

// The data file of one response's difference from the exact one: dB and
// unwrapped phase difference of the variant and of the nonlinear reference,
// by omega; widens [w_lo, w_hi] to its frequencies.
std::string difference_csv(const FrfResult& f, double& w_lo, double& w_hi) {
  const std::size_t w = column(f, "omega"), a = column(f, "theta_amp"),
                    ph = column(f, "theta_phase"), al = column(f, "theta_amp_lin"),
                    pl = column(f, "theta_phase_lin"), ar = column(f, "theta_amp_ref"),
                    pr = column(f, "theta_phase_ref");
  auto db = [](double amp, double exact) {
    return amp > 0.0 && exact > 0.0 ? 20.0 * std::log10(amp / exact) : kNaN;
  };
  std::vector<double> dphase, dphase_ref;
  for (const auto& r : f.rows) {
    dphase.push_back(r[ph] - r[pl]);
    dphase_ref.push_back(r[pr] - r[pl]);
  }
  unwrap(dphase);
  unwrap(dphase_ref);
  std::ostringstream csv;
  csv << "omega,db,dphase,db_ref,dphase_ref\n";
  for (std::size_t k = 0; k < f.rows.size(); ++k) {
    const auto& r = f.rows[k];
    if (r[w] > 0.0 && std::isfinite(r[w])) {
      w_lo = std::isfinite(w_lo) ? std::min(w_lo, r[w]) : r[w];
      w_hi = std::isfinite(w_hi) ? std::max(w_hi, r[w]) : r[w];
    }
    csv << csv_number(r[w]) << ',' << csv_number(db(r[a], r[al])) << ',' << csv_number(dphase[k])
        << ',' << csv_number(db(r[ar], r[al])) << ',' << csv_number(dphase_ref[k]) << '\n';
  }
  return csv.str();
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
  std::error_code ec;
  if (!std::filesystem::exists(csv_path, ec)) {
    throw InputError(fmt::format("{}: is missing or empty", printable(csv_path)));
  }
  InputFile in(csv_path, input_kinds::kTable);
  std::string line;
  if (!in.next_line(line)) throw InputError(fmt::format("{}: is missing or empty", in.label()));
  f.columns = split(line);
  while (in.next_line(line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != f.columns.size()) {
      throw InputError(fmt::format("{}: line {}: {} fields where the header has {}", in.label(),
                                   in.line_number(), cells.size(), f.columns.size()));
    }
    std::vector<double> row;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      row.push_back(cell_number(csv_path, f.columns, in.line_number(), c, cells[c]));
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

  std::vector<std::string> data_files, mag_curves, phase_curves, marks;
  double w_lo = kNaN, w_hi = kNaN;
  for (std::size_t i = 0; i < frfs.size(); ++i) {
    const FrfResult& f = frfs[i];
    const std::string file = plot.data(fmt::format("frf-{}-{}.csv", i + 1, file_id(f.variant())),
                                       difference_csv(f, w_lo, w_hi));
    data_files.push_back(file);
    const std::string style = plot.style(f.info.engine, f.info.variant).gnuplot();
    const std::string title = gp_quote(fmt::format("{} (dt {})", f.variant(), f.info.dt));
    mag_curves.push_back(fmt::format(
        "'{}' using 'omega':'db' with linespoints lw 1.4 ps 0.7 {} title {}", file, style, title));
    phase_curves.push_back(
        fmt::format("'{}' using 'omega':'dphase' with linespoints lw 1.4 ps 0.7 {} title {}", file,
                    style, title));
    if (i == 0) {
      for (auto* curves : {&mag_curves, &phase_curves}) {
        curves->push_back(fmt::format(
            "'{}' using 'omega':'{}' with points pt 6 ps 0.8 lc rgb 'black' title 'nonlinear "
            "reference'",
            file, curves == &mag_curves ? "db_ref" : "dphase_ref"));
        curves->push_back("0 with lines lw 1 lc rgb '#777777' title 'exact, H(Omega)'");
      }
      for (const FrfModePeaks& peak : f.info.peaks) {
        if (!std::isfinite(peak.exact.omega)) continue;
        marks.push_back(
            fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead lc rgb '#bbbbbb' dt 3\n",
                        csv_number(peak.exact.omega)));
      }
    }
  }
  std::string axes =
      "set logscale x\nset xlabel 'forcing frequency Omega (rad/s)'\n"
      "set key outside right noenhanced font ',10'\n";
  if (std::isfinite(w_lo)) {
    const auto [lo, hi] = log_range(w_lo, w_hi);
    axes += fmt::format("set xrange [{}:{}]\n", csv_number(lo), csv_number(hi));
  }
  axes += fmt::format("{}", fmt::join(marks, ""));
  const std::string colours =
      " Colours are engines and line styles variants, as in every figure; the dotted vertical "
      "lines are the exact resonances.";
  doc.figure(plot.figure(
      "bode-magnitude", 1100, 480,
      "Bode plot of the difference from the exact response: amplitude, dB",
      "20 log10(|theta| / |theta_exact|): each variant's steady-state amplitude against the "
      "exact receptance's at each forcing frequency, in dB (0: exact; 1 dB is 12 %), and the "
      "nonlinear reference's, whose difference is the nonlinearity at this forcing." +
          colours,
      axes + "set ylabel 'amplitude difference (dB)'\nplot " +
          fmt::format("{}\n", fmt::join(mag_curves, ", \\\n     ")),
      data_files));
  doc.figure(plot.figure(
      "bode-phase", 1100, 440, "Bode plot of the difference from the exact response: phase",
      "The phase of theta minus the exact receptance's, rad, unwrapped along the frequency "
      "axis (each difference is first taken within (-pi, pi], then continued without jumps of "
      "2 pi), for each variant and the nonlinear reference." +
          colours,
      axes + "set ylabel 'phase difference (rad)'\nplot " +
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
