#include "bench/report/figures.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include <fmt/format.h>

#include "core/modal.h"

namespace modalbench::report {

namespace {

// The two models every figure draws beside the engines, in black and grey so
// that no engine's colour is taken.
constexpr const char* kReferenceStyle = "lc rgb 'black' dt 2";
constexpr const char* kLinearStyle = "lc rgb '#777777' dt 4";
constexpr const char* kRoundingStyle = "lc rgb '#000000' dt 3";

std::string trajectory_csv(const TrajectoryTable& t) {
  std::string out = std::string(kTrajectoryHeader) + "\n";
  for (std::size_t k = 0; k < t.t.size(); ++k) {
    const PlanarState& q = t.engine[k];
    const PlanarState& e = t.reference[k];
    const PlanarState& l = t.linear[k];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_number(t.t[k]),
                       csv_number(q.theta), csv_number(q.x), csv_number(q.thetadot),
                       csv_number(q.xdot), csv_number(e.theta), csv_number(e.x),
                       csv_number(e.thetadot), csv_number(e.xdot), csv_number(l.theta),
                       csv_number(l.x), csv_number(l.thetadot), csv_number(l.xdot));
  }
  return out;
}

// |error| as a positive number for a log axis, or NaN (not drawn) at zero.
double positive(double v) { return v > 0.0 && std::isfinite(v) ? v : kNaN; }

// A variant's errors at each time of its trajectory.
struct ErrorSeries {
  std::vector<double> theta, x, linear_theta, energy_drift;
};

// |theta - theta_ref|, |x - x_ref|, the eigen-solution's |theta_lin -
// theta_ref| and the relative energy drift |E - E0| / E0.
ErrorSeries error_series(const TrajectoryTable& t, const Parameters& p, const PlanarState& s0) {
  const double e0 = energy(p, s0);
  ErrorSeries s;
  for (std::size_t k = 0; k < t.t.size(); ++k) {
    const double drift = std::abs(energy(p, t.engine[k]) - e0) / (e0 != 0.0 ? std::abs(e0) : 1.0);
    s.theta.push_back(positive(std::abs(t.engine[k].theta - t.reference[k].theta)));
    s.x.push_back(positive(std::abs(t.engine[k].x - t.reference[k].x)));
    s.linear_theta.push_back(positive(std::abs(t.linear[k].theta - t.reference[k].theta)));
    s.energy_drift.push_back(positive(drift));
  }
  return s;
}

std::string error_csv(const TrajectoryTable& t, const ErrorSeries& s) {
  std::string out = "t,theta_error,x_error,linear_theta_error,energy_drift\n";
  for (std::size_t k = 0; k < t.t.size(); ++k) {
    out += fmt::format("{},{},{},{},{}\n", csv_number(t.t[k]), csv_number(s.theta[k]),
                       csv_number(s.x[k]), csv_number(s.linear_theta[k]),
                       csv_number(s.energy_drift[k]));
  }
  return out;
}

double peak_of(const TrajectoryTable& t, int c) {
  double peak = 0.0;
  for (const PlanarState& s : t.reference) {
    const double v[4] = {s.theta, s.x, s.thetadot, s.xdot};
    peak = std::max(peak, std::abs(v[c]));
  }
  return peak;
}

std::string rounding_note(const Report& r) {
  if (r.trajectory_digits == 0) return "";
  return fmt::format(
      " trajectory.csv keeps {} significant digits, so errors below about {} rad (the dotted "
      "line) are its rounding, not the engine's.",
      r.trajectory_digits, sci(0.5 * std::pow(10.0, 1 - r.trajectory_digits) * r.theta_peak));
}

// The grid of one panel per engine: two columns, a key beside each panel.
Grid engine_grid(const Report& r) {
  const int rows = std::max(1, (static_cast<int>(r.engines.size()) + 1) / 2);
  return {1300, 50 + rows * 280, rows, 2, 50, 0, 75, 215, 30, 52};
}

// The start of a figure of one panel per engine.
std::string panels_start(const std::string& title) {
  return fmt::format(
      "set multiplot title {} noenhanced font ',13'\nset key font ',9' samplen 3 spacing 0.9\n"
      "set title font ',11' offset 0,-0.4\nset tics font ',9'\n"
      "set xlabel font ',10' offset 0,0.6\nset ylabel font ',10' offset 1.5,0\n",
      gp_quote(title));
}

// Pairs of an engine's variants whose trajectories are the same to within
// round-off, as caption text.
std::vector<std::string> coinciding(const Report& r, const std::vector<std::size_t>& drawn) {
  std::vector<std::string> same;
  for (std::size_t a = 0; a < drawn.size(); ++a) {
    for (std::size_t b = a + 1; b < drawn.size(); ++b) {
      const TrajectoryTable& ta = *r.variants[drawn[a]].trajectory;
      const TrajectoryTable& tb = *r.variants[drawn[b]].trajectory;
      if (ta.t.size() != tb.t.size()) continue;
      double diff = 0.0, peak = 0.0;
      for (std::size_t k = 0; k < ta.t.size(); ++k) {
        diff = std::max(diff, std::abs(ta.engine[k].theta - tb.engine[k].theta));
        peak = std::max(peak, std::abs(ta.engine[k].theta));
      }
      if (diff <= 1e-9 * peak) {
        same.push_back(fmt::format("{} and {} ({})", r.variants[drawn[a]].full,
                                   r.variants[drawn[b]].variant,
                                   diff == 0.0 ? std::string("identical")
                                               : fmt::format("theta within {} rad", sci(diff))));
      }
    }
  }
  return same;
}

}  // namespace

void register_series(Plotter& plot, const Report& r) {
  for (const EngineData& e : r.engines) {
    for (std::size_t i : e.variants) plot.add_series(r.variants[i].engine, r.variants[i].variant);
  }
}

// The paper's Figures 7 to 10 for an engine's variants: a row of four panels
// per variant, the same axes in every row.
FigureRef paper_figure(Plotter& plot, const Report& r, const EngineData& e,
                       const std::vector<std::size_t>& drawn) {
  const char* names[4] = {"theta", "x", "thetadot", "xdot"};
  const char* units[4] = {"theta (rad)", "x (m)", "thetadot (rad/s)", "xdot (m/s)"};
  const char* figs[4] = {"Fig. 7", "Fig. 8", "Fig. 9", "Fig. 10"};
  const int rows = std::max<int>(1, static_cast<int>(drawn.size()));
  const Grid grid{1300, 75 + rows * 150 + 30, rows, 4, 75, 30, 62, 14, 22, 16};
  std::string body = fmt::format(
      "set multiplot title {} noenhanced font ',13'\n"
      "set key at screen 0.5,{:.4f} center top horizontal maxrows 1 noenhanced font ',11' samplen "
      "4 width 2\n"
      "set tics font ',8'\nset title font ',10' offset 0,-0.6\nset format y '%.2g'\n",
      gp_quote(fmt::format("{} on {}, dt = {} s: each variant against the nonlinear reference "
                           "and the eigen-solution",
                           e.name, r.scenario, dt_str(r.dt))),
      1.0 - 30.0 / grid.height);
  std::vector<std::string> files, diverged;
  double t_end = 0.0;
  for (std::size_t i : drawn) t_end = std::max(t_end, r.variants[i].trajectory->t.back());
  body += fmt::format("set xrange [0:{}]\n", csv_number(t_end));
  for (int row = 0; row < static_cast<int>(drawn.size()); ++row) {
    const VariantData& v = r.variants[drawn[static_cast<std::size_t>(row)]];
    const std::string data = plot.data(v.id + "_trajectory.csv", trajectory_csv(*v.trajectory));
    files.push_back(data);
    const std::string style = plot.style(v.engine, v.variant).gnuplot();
    std::string mark;
    if (v.status == "diverged") {
      mark =
          fmt::format(" (DIVERGED at t = {} s)", sig(measured(*v.row, &Measured::diverged_at), 4));
      diverged.push_back(v.full);
    }
    for (int c = 0; c < 4; ++c) {
      // The references' range, so that a diverging engine leaves the axes readable.
      const double peak = peak_of(*v.trajectory, c);
      body += grid.place(row, c);
      body += row + 1 == rows ? "set xlabel 'time t (s)' font ',9' offset 0,0.8\nset format x\n"
                              : "unset xlabel\nset format x ''\n";
      body += fmt::format(
          "set title {} noenhanced\nset yrange [{}:{}]\n"
          "plot '{}' using 't':'{}' with lines lw 1.8 {} title {} noenhanced, \\\n"
          "     '' using 't':'{}_ref' with lines lw 1.4 {} title 'nonlinear reference', \\\n"
          "     '' using 't':'{}_lin' with lines lw 1.2 {} title 'eigen-solution (linear)'\n",
          gp_quote(c == 0 ? fmt::format("{}{}: {} ({})", v.full, mark, units[c], figs[c])
                          : fmt::format("{} ({})", units[c], figs[c])),
          csv_number(-1.35 * peak), csv_number(1.35 * peak), data, names[c], style,
          gp_quote("the engine variant named over each row (its colour and line style)"), names[c],
          kReferenceStyle, names[c], kLinearStyle);
      if (row == 0 && c == 0) body += "unset key\n";  // one legend for every panel
    }
  }
  body += "unset multiplot\n";
  return plot.figure(
      e.id + "_paper", grid.width, grid.height,
      fmt::format("{}: theta, x, thetadot and xdot against both models", e.name),
      fmt::format(
          "Every variant of {} on {} at dt = {} s, a row each: the engine (its colour and line "
          "style), the nonlinear reference (dashed black), the eigen-solution (dash-dot grey); "
          "each column has the same axes in every row.{}",
          e.name, r.scenario, dt_str(r.dt),
          diverged.empty() ? std::string()
                           : fmt::format(" {} diverged; the axes keep the references' range.",
                                         fmt::join(diverged, ", "))),
      body, files);
}

std::string error_data(Plotter& plot, const Report& r, const VariantData& v) {
  const ErrorSeries s = error_series(*v.trajectory, r.parameters, r.initial);
  return plot.data(v.id + "_errors.csv", error_csv(*v.trajectory, s));
}

// Every engine's variants over time on one log axis shared by all panels:
// the error against the nonlinear reference, or the energy drift.
FigureRef error_figure(Plotter& plot, const Report& r,
                       const std::map<std::size_t, std::string>& error_files, bool energy_figure,
                       std::vector<std::string>& left_out) {
  Extent extent;
  double t_end = 0.0;
  std::vector<std::vector<std::size_t>> drawn(r.engines.size());
  for (std::size_t k = 0; k < r.engines.size(); ++k) {
    for (std::size_t i : r.engines[k].variants) {
      const VariantData& v = r.variants[i];
      if (error_files.find(i) == error_files.end()) {
        left_out.push_back(fmt::format("{} ({})", v.full, v.row ? status_text(*v.row) : "absent"));
        continue;
      }
      drawn[k].push_back(i);
      const ErrorSeries s = error_series(*v.trajectory, r.parameters, r.initial);
      extent.add(energy_figure ? s.energy_drift : s.theta);
      if (!energy_figure) extent.add(s.linear_theta);
      t_end = std::max(t_end, v.trajectory->t.back());
    }
  }
  double rounding = kNaN;
  if (r.trajectory_digits > 0) {
    rounding = energy_figure ? std::pow(10.0, 1 - r.trajectory_digits)
                             : 0.5 * std::pow(10.0, 1 - r.trajectory_digits) * r.theta_peak;
    extent.add(rounding);
  }
  const std::string what = energy_figure ? "relative energy drift" : "theta error";
  const std::string title =
      fmt::format("{} over time, {} at dt = {} s, every engine on the same axes", what, r.scenario,
                  dt_str(r.dt));
  const Grid grid = engine_grid(r);
  std::string body = panels_start(title);
  body += fmt::format(
      "set logscale y\nset format y '10^{{%L}}'\nset xlabel 'time t (s)'\nset ylabel {} "
      "noenhanced\nset xrange [0:{}]\n",
      gp_quote(energy_figure ? "|E(t) - E(0)| / E(0)" : "|theta - theta_ref| (rad)"),
      csv_number(t_end > 0.0 ? t_end : 1.0));
  body += log_axis('y', extent, 14.0);
  std::vector<std::string> files, same;
  for (std::size_t k = 0; k < r.engines.size(); ++k) {
    const EngineData& e = r.engines[k];
    body += grid.place(static_cast<int>(k) / 2, static_cast<int>(k) % 2) +
            fmt::format("set title {} noenhanced\n", gp_quote(e.name));
    std::vector<std::string> plots;
    for (std::size_t i : drawn[k]) {
      const VariantData& v = r.variants[i];
      const std::string& file = error_files.at(i);
      const int every = std::max<int>(1, static_cast<int>(v.trajectory->t.size() / 8));
      plots.push_back(fmt::format(
          "'{}' using 't':'{}' with linespoints lw 1.6 pi {} ps 0.9 {} title {} noenhanced", file,
          energy_figure ? "energy_drift" : "theta_error", every,
          plot.style(v.engine, v.variant).gnuplot(),
          gp_quote(v.variant + (v.status == "diverged" ? " (diverged)" : ""))));
      files.push_back(file);
    }
    if (!energy_figure && !drawn[k].empty()) {
      plots.push_back(fmt::format(
          "'{}' using 't':'linear_theta_error' with lines lw 1.2 {} title 'eigen-solution'",
          error_files.at(drawn[k].front()), kLinearStyle));
    }
    if (!plots.empty() && std::isfinite(rounding)) {
      plots.push_back(fmt::format("{} with lines lw 1 {} title 'rounding of trajectory.csv'",
                                  csv_number(rounding), kRoundingStyle));
    }
    if (plots.empty()) {
      body +=
          "set label 1 'no variant of this engine ran' at graph 0.2,0.5\nplot NaN notitle\n"
          "unset label 1\n";
    } else {
      body += fmt::format("plot {}\n", fmt::join(plots, ", \\\n     "));
    }
    const std::vector<std::string> s = coinciding(r, drawn[k]);
    same.insert(same.end(), s.begin(), s.end());
  }
  body += "unset multiplot\n";
  std::string caption =
      energy_figure
          ? fmt::format(
                "|E(t) - E(0)| / E(0), with E = T + U on the engine's state, every variant, a "
                "panel per engine with the same axes.{}",
                r.trajectory_digits > 0
                    ? fmt::format(" The energy is computed from trajectory.csv's {} significant "
                                  "digits, so a drift below about {} (the dotted line) is their "
                                  "rounding; the drift table uses every step at full precision.",
                                  r.trajectory_digits, sci(std::pow(10.0, 1 - r.trajectory_digits)))
                    : std::string())
          : fmt::format(
                "|theta_engine(t) - theta_reference(t)| for every variant, a panel per engine "
                "with the same axes, with the eigen-solution's distance from the nonlinear "
                "reference (grey) for scale.{}",
                rounding_note(r));
  caption += " Colours are engines and line styles variants, as in every figure.";
  if (!same.empty()) {
    caption +=
        fmt::format(" Coinciding curves, drawn one over the other: {}.", fmt::join(same, "; "));
  }
  if (!left_out.empty()) caption += fmt::format(" Not drawn: {}.", fmt::join(left_out, ", "));
  return plot.figure(energy_figure ? "energy_time" : "error_time", grid.width, grid.height, title,
                     caption, body, files);
}

// Every engine's convergence, a panel each on the same log-log axes.
FigureRef convergence_figure(Plotter& plot, const Report& r) {
  std::vector<std::string> files, left_out;
  std::vector<std::vector<std::string>> plots(r.engines.size());
  Extent dts, errors;
  for (std::size_t k = 0; k < r.engines.size(); ++k) {
    for (std::size_t i : r.engines[k].variants) {
      const VariantData& v = r.variants[i];
      std::string csv = "dt,rms_theta_error\n";
      int points = 0;
      std::vector<std::string> bad;
      for (const SummaryRow& row : r.results.summary) {
        if (row.engine != v.engine || row.variant != v.variant || row.scenario != r.scenario)
          continue;
        const double err = measured(row, &Measured::rms_theta_vs_nonlinear);
        if (row.status == "ok" && err > 0.0) {
          csv += fmt::format("{},{}\n", csv_number(row.dt), csv_number(err));
          dts.add(row.dt);
          errors.add(err);
          ++points;
        } else {
          bad.push_back(fmt::format("dt {} {}", dt_str(row.dt), status_text(row)));
        }
      }
      if (!bad.empty()) left_out.push_back(fmt::format("{} ({})", v.full, fmt::join(bad, ", ")));
      if (points == 0) continue;
      const std::string file = plot.data(v.id + "_convergence.csv", csv);
      files.push_back(file);
      const ConvergenceRow* c = convergence_row(r, v, r.scenario);
      const std::string nominal = v.info && v.info->nominal_order
                                      ? fmt::format(", nominal {}", *v.info->nominal_order)
                                      : "";
      plots[k].push_back(fmt::format(
          "'{}' using 'dt':'rms_theta_error' with linespoints lw 1.6 ps 1.1 {} title {} "
          "noenhanced",
          file, plot.style(v.engine, v.variant).gnuplot(),
          gp_quote(fmt::format("{}: {}{}", v.variant, order_text(c), nominal))));
    }
  }
  const std::string title = fmt::format(
      "Convergence: RMS theta error against dt on {}, every engine on the same axes", r.scenario);
  const Grid grid = engine_grid(r);
  std::string body = panels_start(title) +
                     "set logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\n"
                     "set xlabel 'time step dt (s)'\nset ylabel 'RMS theta error (rad)'\n" +
                     log_axis('x', dts, 30.0) + log_axis('y', errors, 30.0);
  for (std::size_t k = 0; k < r.engines.size(); ++k) {
    body += grid.place(static_cast<int>(k) / 2, static_cast<int>(k) % 2) +
            fmt::format("set title {} noenhanced\n", gp_quote(r.engines[k].name));
    body += plots[k].empty()
                ? "set label 1 'no job of this engine ran to the end' at graph 0.2,0.5\n"
                  "plot NaN notitle\nunset label 1\n"
                : fmt::format("plot {}\n", fmt::join(plots[k], ", \\\n     "));
  }
  body += "unset multiplot\n";
  std::string caption = fmt::format(
      "RMS error of theta against the nonlinear reference at each time step of the sweep on "
      "{}, a panel per engine with the same axes (colours are engines and line styles variants, "
      "as in every figure). The legend gives the observed order: the least-squares slope over "
      "the steps in the asymptotic range (convergence.csv).",
      r.scenario);
  if (!left_out.empty()) caption += fmt::format(" Not drawn: {}.", fmt::join(left_out, "; "));
  return plot.figure("convergence", grid.width, grid.height, title, caption, body, files);
}

// The paper's Figure 6: the system drawn in each mode shape.
FigureRef mode_figure(Plotter& plot, const Report& r) {
  const ModalSolution m = linear_response(r.parameters, r.initial).modes;
  const Parameters& p = r.parameters;
  const double amplitude = 20.0 * std::numbers::pi / 180.0;  // drawn exaggerated
  const double cart_rest = p.L * 0.9 + 0.25, half = 0.07;
  std::string body = fmt::format(
      "set multiplot layout 1,2 title {} noenhanced font ',13'\n"
      "set datafile nocolumnheaders\n"
      "set size ratio -1\nset xlabel 'horizontal position (m)'\nset ylabel 'height (m)'\n"
      "set key top right\n",
      gp_quote(
          fmt::format("Mode shapes of {} (paper Fig. 6), drawn at theta = +/-20 deg", r.scenario)));
  std::vector<std::string> files;
  for (int i = 0; i < 2; ++i) {
    // Three configurations (rest, +, -), each as line segments: the rod,
    // the spring and the cart's outline; then the bobs.
    std::string lines = "# x (m), z (m): rod, spring and cart outline of each configuration\n";
    std::string bobs = "# x (m), z (m): bob centre at rest, +shape, -shape\n";
    for (int s = 0; s < 3; ++s) {
      const double sign = s == 0 ? 0.0 : (s == 1 ? 1.0 : -1.0);
      const double th = sign * (m.shapes(0, i) != 0.0 ? amplitude : 0.0);
      const double x = sign * amplitude * (m.shapes(0, i) != 0.0 ? m.ratio(i) : 1.0);
      const double bx = p.L * std::sin(th), bz = -p.L * std::cos(th);
      const double px = p.a * std::sin(th), pz = -p.a * std::cos(th);
      const double cx = cart_rest + x, cz = -p.a;
      lines += fmt::format("0,0\n{},{}\n\n\n", bx, bz);
      lines += fmt::format("{},{}\n{},{}\n\n\n", px, pz, cx - half, cz);
      lines += fmt::format("{0},{1}\n{2},{1}\n{2},{3}\n{0},{3}\n{0},{1}\n\n\n", cx - half,
                           cz - 0.035, cx + half, cz + 0.035);
      bobs += fmt::format("{},{}\n", bx, bz);
    }
    const std::string lf = plot.data(fmt::format("mode{}_lines.csv", i + 1), lines);
    const std::string bf = plot.data(fmt::format("mode{}_bobs.csv", i + 1), bobs);
    files.push_back(lf);
    files.push_back(bf);
    const std::string shape = m.shapes(0, i) != 0.0
                                  ? fmt::format("x/theta = {:.4f} m/rad", m.ratio(i))
                                  : std::string("the cart alone");
    body += fmt::format(
        "set title {} noenhanced\n"
        "set xrange [-0.25:{}]\nset yrange [{}:0.08]\n"
        "set arrow 1 from -0.2,{} to {},{} nohead lc rgb '#888888' lw 1 dt 3\n"
        "set label 1 'pivot' at 0.03,0.03 font ',9' tc rgb '#555555'\n"
        "set label 2 'rail' at -0.19,{} font ',9' tc rgb '#555555'\n"
        "set label 3 'cart at rest' at {},{} center font ',9' tc rgb '#555555'\n"
        "set label 4 'spring' at {},{} center font ',9' tc rgb '#555555'\n"
        "plot for [k=0:2] '{}' index k using 1:2 with lines lw 3 lc rgb '#bbbbbb' "
        "notitle, \\\n"
        "     for [k=3:5] '{}' index k using 1:2 with lines lw 3 lc rgb '#1f4fd8' "
        "title (k==3 ? '+ mode shape' : ''), \\\n"
        "     for [k=6:8] '{}' index k using 1:2 with lines lw 3 lc rgb '#d62728' "
        "title (k==6 ? '- mode shape' : ''), \\\n"
        "     '{}' every ::0::0 using 1:2 with points pt 7 ps 3 lc rgb '#bbbbbb' title "
        "'at rest', \\\n"
        "     '' every ::1::1 using 1:2 with points pt 7 ps 3 lc rgb '#1f4fd8' notitle, \\\n"
        "     '' every ::2::2 using 1:2 with points pt 7 ps 3 lc rgb '#d62728' notitle\n",
        gp_quote(fmt::format("Mode {}: omega = {:.4f} rad/s (f = {:.4f} Hz), {}", i + 1, m.omega(i),
                             m.frequency_hz(i), shape)),
        cart_rest + 0.35, -p.L - 0.08, -p.a - 0.035, cart_rest + 0.3, -p.a - 0.035, -p.a - 0.06,
        cart_rest, -p.a + 0.065, 0.5 * (cart_rest - half), -p.a - 0.03, lf, lf, lf, bf);
  }
  body += "unset multiplot\n";
  return plot.figure(
      "modes", 1300, 470, fmt::format("Mode shapes of {} (paper Fig. 6)", r.scenario),
      fmt::format("The pendulum (pivot at the origin, bob as a disc) and the cart on its rail in "
                  "each mode of the eigen-solution, at theta = +20 deg (blue) and -20 deg (red) "
                  "with the cart displaced by x = (x/theta) theta; grey: at rest. The "
                  "angle is exaggerated for legibility; the spring's rest length is a drawing "
                  "choice (the model's horizontal spring has none)."),
      body, files);
}

FigureRef time_figure(Plotter& plot, const Report& r) {
  std::string csv = "variant,ns_per_step,ns_min,ns_max,colour\n";
  std::vector<std::string> left_out;
  int bars = 0;
  bool spread = false;  // repetitions give a min to max
  for (const EngineData& e : r.engines) {
    for (std::size_t i : e.variants) {
      const VariantData& v = r.variants[i];
      const BenchmarkTiming* t = step_timing(r, v);
      if (t == nullptr) {
        const BenchmarkTiming* any = r.bench->find("step", v.full, r.scenario, r.dt);
        left_out.push_back(
            fmt::format("{} ({})", v.full, any && !any->error.empty() ? any->error : "no timing"));
        continue;
      }
      std::string label = v.full;
      std::replace(label.begin(), label.end(), ',', ' ');
      std::replace(label.begin(), label.end(), '"', '\'');
      csv += fmt::format("\"{}\",{},{},{},{}\n", label, csv_number(t->ns_per_step),
                         csv_number(t->ns_min), csv_number(t->ns_max),
                         std::stoi(plot.colour(v.engine).substr(1), nullptr, 16));
      ++bars;
      spread = spread || t->repetitions > 1;
    }
  }
  const std::string file = plot.data("time_per_step.csv", csv);
  std::string floors;
  std::vector<std::string> floor_text;
  const char* floor_names[2] = {"rk4", "semi-implicit-euler"};
  const char* floor_styles[2] = {"dt 2 lc rgb 'black'", "dt 3 lc rgb '#555555'"};
  for (int k = 0; k < 2; ++k) {
    const BenchmarkTiming* f = r.bench->find("floor", floor_names[k], r.scenario);
    if (f == nullptr || !std::isfinite(f->ns_per_step)) continue;
    floors += fmt::format(
        ", \\\n     {} with lines lw 2 {} title {}", csv_number(f->ns_per_step), floor_styles[k],
        gp_quote(fmt::format("floor: core's {} ({:.3g} ns)", floor_names[k], f->ns_per_step)));
    floor_text.push_back(fmt::format("{} {:.3g} ns", floor_names[k], f->ns_per_step));
  }
  const std::string title =
      fmt::format("Time per step of every variant, {} at dt = {} s", r.scenario, dt_str(r.dt));
  std::string body = fmt::format(
      "set title {} noenhanced\nset logscale y\nset format y '10^{{%L}}'\n"
      "set ylabel 'CPU time per step (ns)'\nset style fill solid 0.85 border -1\n"
      "set boxwidth 0.7\nset xtics rotate by -40 left noenhanced font ',10'\n"
      "set key outside below center horizontal noenhanced\nset xrange [-0.6:{}]\n",
      gp_quote(title), std::max(bars, 1) - 0.4);
  const std::string errorbars =
      spread ? ", \\\n     '' using 0:'ns_per_step':'ns_min':'ns_max' with yerrorbars lc rgb "
               "'black' pt 0 ps 0 title 'min to max over repetitions'"
             : "";
  body += bars == 0 ? "set label 1 'no step timing in the benchmark file' at graph 0.3,0.5\n"
                      "plot [0:1] [1:10] NaN notitle\n"
                    : fmt::format(
                          "plot '{}' using 0:'ns_per_step':'colour':xtic(1) with boxes lc "
                          "rgb variable notitle{}{}\n",
                          file, errorbars, floors);
  std::string caption = fmt::format(
      "{} of one step() (Google Benchmark, step/<variant>/{}), bars coloured by engine; the "
      "lines are the cost floor, core's own integrators on the same 4-state system ({}).",
      spread ? "Median CPU time over the repetitions" : "CPU time (one run each)", r.scenario,
      floor_text.empty() ? std::string("not in the benchmark file")
                         : fmt::format("{}", fmt::join(floor_text, ", ")));
  if (!left_out.empty()) caption += fmt::format(" Not drawn: {}.", fmt::join(left_out, ", "));
  return plot.figure("time_per_step", 1150, 680, title, caption, body, {file});
}

FigureRef work_figure(Plotter& plot, const Report& r) {
  std::string plots;
  std::vector<std::string> files, left_out;
  Extent costs, errors;
  for (std::size_t ei = 0; ei < r.engines.size(); ++ei) {
    for (std::size_t i : r.engines[ei].variants) {
      const VariantData& v = r.variants[i];
      const std::vector<WorkPoint> p = work_points(r, v);
      if (p.empty()) {
        left_out.push_back(v.full);
        continue;
      }
      std::string csv = "cost_s_per_s,rms_theta_error,dt\n";
      for (const WorkPoint& w : p) {
        csv += fmt::format("{},{},{}\n", csv_number(w.cost), csv_number(w.error), csv_number(w.dt));
        costs.add(w.cost);
        errors.add(w.error);
      }
      const std::string file = plot.data(v.id + "_work_precision.csv", csv);
      files.push_back(file);
      plots += fmt::format(
          "{}'{}' using 'cost_s_per_s':'rms_theta_error' with linespoints lw 1.5 ps 1.3 {} "
          "title {} noenhanced",
          plots.empty() ? "" : ", \\\n     ", file, plot.style(v.engine, v.variant).gnuplot(),
          gp_quote(v.full));
    }
  }
  const std::string title = fmt::format("Work-precision on {}: error against cost", r.scenario);
  std::string body = fmt::format(
      "set title {} noenhanced\nset logscale xy\nset format x '10^{{%L}}'\n"
      "set format y '10^{{%L}}'\n"
      "set xlabel 'cost: CPU time per simulated second (s/s), from the benchmark'\n"
      "set ylabel 'RMS theta error vs nonlinear reference (rad)'\n"
      "set key outside right top Left reverse noenhanced font ',10'\n",
      gp_quote(title));
  body += log_axis('x', costs, 30.0) + log_axis('y', errors, 30.0);
  body += plots.empty() ? "set label 1 'no variant has both a timing and an accuracy' at graph "
                          "0.2,0.5\nplot [1e-4:1] [1:10] NaN notitle\n"
                        : "plot " + plots + "\n";
  std::string caption = fmt::format(
      "Each point is one time step of the sweep on {}: its RMS theta error (sweep) against the "
      "benchmark's median CPU time per step divided by dt, the CPU time one simulated second "
      "costs; colours are engines, line styles and markers variants, as in every figure. Down and "
      "to the left is better.",
      r.scenario);
  if (!left_out.empty()) {
    caption += fmt::format(" Not drawn (no job that ran to the end with a timing): {}.",
                           fmt::join(left_out, ", "));
  }
  return plot.figure("work_precision", 1250, 700, title, caption, body, files);
}

}  // namespace modalbench::report
