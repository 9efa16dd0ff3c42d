// The report's figures, each drawn by gnuplot from data files the Plotter
// writes: the paper's Figures 6 to 10, the error and energy drift over time,
// convergence, time per step and work-precision. Each engine has one colour
// and each variant one line style in all of them (Plotter::style).
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "bench/report/data.h"
#include "bench/report/plot.h"

namespace modalbench::report {

/// The paper's Figure 6: the system drawn in each mode shape of the focus
/// scenario's eigen-solution (needs r.have_parameters).
FigureRef mode_figure(Plotter& plot, const Report& r);

/// Registers every engine and variant with the Plotter in the report's
/// order, so that each engine has its colour and each variant its line style
/// in every figure, whichever figure draws it first.
void register_series(Plotter& plot, const Report& r);

/// The paper's Figures 7 to 10 for an engine's variants with a trajectory
/// (`drawn`, indices into r.variants): theta, x, thetadot and xdot of the
/// engine and both models, a row of four panels per variant on the same
/// axes.
FigureRef paper_figure(Plotter& plot, const Report& r, const EngineData& e,
                       const std::vector<std::size_t>& drawn);

/// The data file of a variant's errors over time (for error_figure):
/// |theta - theta_ref|, |x - x_ref|, the eigen-solution's theta error and
/// the relative energy drift. Returns its path in the report.
std::string error_data(Plotter& plot, const Report& r, const VariantData& v);

/// Every engine's variants over time from their error files (variant index
/// to file), a panel per engine on one shared log axis: the theta error
/// against the nonlinear reference, or (`energy_figure`) the energy drift.
/// Variants without a file are named in `left_out`.
FigureRef error_figure(Plotter& plot, const Report& r,
                       const std::map<std::size_t, std::string>& error_files, bool energy_figure,
                       std::vector<std::string>& left_out);

/// Convergence: RMS theta error against dt, log-log, on the focus scenario,
/// a panel per engine on shared axes, each variant's observed order in the
/// legend.
FigureRef convergence_figure(Plotter& plot, const Report& r);

/// Time per step of every variant, bars by engine, the cost floor as lines
/// (needs r.bench).
FigureRef time_figure(Plotter& plot, const Report& r);

/// Work-precision: RMS theta error against CPU seconds per simulated
/// second, every variant (needs r.bench).
FigureRef work_figure(Plotter& plot, const Report& r);

}  // namespace modalbench::report
