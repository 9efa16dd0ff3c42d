// The report's figures, each drawn by gnuplot from data files the Plotter
// writes: the paper's Figures 6 to 10, the error and energy drift over time,
// convergence, time per step and work-precision.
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

/// The paper's Figures 7 to 10 for one variant with a trajectory: theta, x,
/// thetadot and xdot of the engine and both models, four panels.
FigureRef paper_figure(Plotter& plot, const Report& r, const VariantData& v);

/// The data file of a variant's errors over time (for engine_error_figure):
/// |theta - theta_ref|, |x - x_ref|, the eigen-solution's theta error and
/// the relative energy drift. Returns its path in the report.
std::string error_data(Plotter& plot, const Report& r, const VariantData& v);

/// One engine's variants on a log axis from their error files (variant
/// index to file): the theta error against the nonlinear reference, or
/// (`energy_figure`) the energy drift. Variants without a file are named in
/// `left_out`.
FigureRef engine_error_figure(Plotter& plot, const Report& r, const EngineData& e,
                              const std::map<std::size_t, std::string>& error_files,
                              bool energy_figure, std::vector<std::string>& left_out);

/// One engine's convergence: RMS theta error against dt, log-log, on the
/// focus scenario, each variant's observed order in the legend.
FigureRef convergence_figure(Plotter& plot, const Report& r, const EngineData& e);

/// Time per step of every variant, bars by engine, the cost floor as lines
/// (needs r.bench).
FigureRef time_figure(Plotter& plot, const Report& r);

/// Work-precision: RMS theta error against CPU seconds per simulated
/// second, every variant (needs r.bench).
FigureRef work_figure(Plotter& plot, const Report& r);

}  // namespace modalbench::report
