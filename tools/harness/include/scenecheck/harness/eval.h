#pragma once
// The paper's experiments and our own sweeps, run in simulation through the whole stack
// (`scenecheck eval ...`). Each returns a report with the DESIGN.md JSON keys.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scenecheck/sim/catalog.h"

namespace scenecheck::harness {

// --- eval stability -----------------------------------------------------------------------

/// One injected offset of a top object on a bottom object.
struct StabilityCase {
  std::string pair;              ///< "top_type/bottom_type"
  char axis = 'x';               ///< offset axis in the bottom's frame
  double offset_m = 0.0;
  double tipping_m = 0.0;        ///< offset at which the top's centre of mass leaves the support
  bool in_band = false;          ///< |offset - tipping| <= band
  bool perceived_on = false;     ///< the KB found on(top, bottom)
  double stability = 0.0;        ///< eq. 8 as the KB computed it (0 when not perceived)
  bool predicted_stable = false; ///< stable(top, bottom) believed
  bool physics_stable = false;   ///< what the physics then did (forward simulation)
  bool oracle_consistent = true; ///< forward simulation agrees with the centre-of-mass test
  bool agree() const { return predicted_stable == physics_stable; }
};

struct StabilityEvalOptions {
  int frames = 6;                 ///< frames observed before the physics is let go
  double band_m = 0.005;          ///< cases this close to the tipping point are reported apart
  int offsets_per_axis = 13;      ///< from centred to 1.5 x the tipping offset
  std::function<void(const StabilityCase&)> on_case;
};

struct StabilityReport {
  std::vector<StabilityCase> cases;
  double threshold = 0.0;  ///< the KB's stable_min_stability used for the predictions
  /// Agreement outside the band for other thresholds, computed from the same cases.
  std::vector<std::pair<double, double>> threshold_sweep;
  int agree() const;
  int outside_band() const;
  int outside_band_agree() const;
};

/// A sweep of injected offsets (both axes, several object pairs): the KB's stability
/// prediction from perceived frames versus what the physics then did.
StabilityReport EvalStability(const sim::Catalog& catalog, const StabilityEvalOptions& options);
std::string ToJson(const StabilityReport& report);

}  // namespace scenecheck::harness
