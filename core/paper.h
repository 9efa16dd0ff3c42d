// The numbers the paper (Öksüz, "Vibration Analysis: Validation of the
// Mathematical Model and the Physical Simulink Multibody Model", section 4)
// prints, beside the values the model gives for the same configuration, with
// the errata of docs/model.md flagged.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "core/modal.h"
#include "core/model.h"

namespace modalbench {

/// One erratum of the paper, as docs/model.md lists it.
struct Erratum {
  int number;
  std::string_view text;
};

/// The five errata, numbered as in docs/model.md.
std::span<const Erratum> paper_errata();

/// A value printed in the paper and the model's value of the same quantity.
struct PrintedValue {
  std::string_view quantity;  ///< e.g. "lambda_1"
  std::string_view where;     ///< e.g. "eq. 11"
  std::string_view unit;      ///< unit of both values
  double printed;             ///< as printed (in `unit`)
  int decimals;               ///< decimals printed
  double computed;            ///< the model's value (in `unit`)
  int erratum;                ///< docs/model.md's erratum number, 0 for none
  std::string_view note;      ///< what the printed value really is, if wrong

  /// True when the computed value rounds to the printed one.
  bool agrees() const;
};

/// The paper's parameters (m1 = 4, m2 = 6, k = 100, L = 0.4, a = 0.2,
/// g = 9.81), whatever bob_radius, and its initial state (5 deg, 0.02 m, at
/// rest), on the hinge. The paper's printed values refer to this
/// configuration only.
bool is_paper_configuration(const Parameters& p, const State& s0);

/// Every number of the paper's section 4 beside the model's value, for a
/// response from the paper's configuration.
std::vector<PrintedValue> compare_with_paper(const ModalResponse& r);

}  // namespace modalbench
