#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "scenecheck/harness/eval.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"
#include "in_order.h"
#include "frame_record.h"

namespace scenecheck::harness {
namespace {

/// A pair of objects to stack. Parametric types carry their size and colour.
struct PairSpec {
  sim::ObjectDesc top;  ///< type (and size, colour) only: ids and placement are the sweep's
  sim::ObjectDesc bottom;
  double bottom_half_x_m;   ///< the bottom's half extents: the tipping offsets of a
  double bottom_half_y_m;   ///< top whose centre of mass is at its centre
  std::string name;
};

sim::ObjectDesc OfType(const std::string& type) {
  sim::ObjectDesc o;
  o.type = type;
  return o;
}

std::vector<PairSpec> Pairs() {
  // A block on a column narrower than itself.
  sim::ObjectDesc column = OfType("unknown_box");
  column.size_m = Eigen::Vector3d(0.04, 0.04, 0.08);
  column.colour = sim::Rgb{60, 90, 220};
  return {
      {OfType("red_block"), OfType("blue_block"), 0.03, 0.03, "red_block/blue_block"},
      {OfType("yellow_block"), OfType("black_box"), 0.10, 0.075, "yellow_block/black_box"},
      {OfType("green_block"), OfType("striped_box"), 0.15, 0.10, "green_block/striped_box"},
      {OfType("red_block"), column, 0.02, 0.02, "red_block/column"},
  };
}

/// The bottom on the table, the top on it shifted by offset_m along one axis.
sim::SceneDescription PairScene(const PairSpec& p, char axis, double offset_m,
                                const sim::Catalog& catalog) {
  sim::SceneDescription scene;
  scene.path = "stability sweep";
  scene.name = "stability";
  scene.table = sim::TableDesc{};
  sim::ObjectDesc bottom = p.bottom, top = p.top;
  bottom.id = "bottom";
  bottom.xyz_m = Eigen::Vector3d(1.15, 0.0, 0.72);
  top.id = "top";
  top.on = "bottom";
  top.offset_m = Eigen::Vector2d(axis == 'x' ? offset_m : 0.0, axis == 'y' ? offset_m : 0.0);
  scene.objects = {bottom, top};
  sim::ValidateScene(scene, catalog);
  return scene;
}

}  // namespace

int StabilityReport::agree() const {
  return static_cast<int>(std::count_if(cases.begin(), cases.end(),
                                        [](const StabilityCase& c) { return c.agree(); }));
}
int StabilityReport::outside_band() const {
  return static_cast<int>(std::count_if(cases.begin(), cases.end(),
                                        [](const StabilityCase& c) { return !c.in_band; }));
}
int StabilityReport::outside_band_agree() const {
  return static_cast<int>(std::count_if(cases.begin(), cases.end(), [](const StabilityCase& c) {
    return !c.in_band && c.agree();
  }));
}

/// One case: the pair with its top offset along `axis`, perceived as released, its eq. 8
/// prediction against what the physics does.
StabilityCase RunCase(const sim::Catalog& catalog, const StabilityEvalOptions& options,
                      const StackConfig& config, const PairSpec& pair, char axis,
                      double offset, double tipping) {
  const sim::SceneDescription scene = PairScene(pair, axis, offset, catalog);
  sim::World world(scene, catalog);
  sim::RgbdCamera camera(sim::SensorOf(scene.robot), sim::MakeOsMesaRenderer());
  StackContext context;
  context.scene = scene.name;
  context.config = config;
  context.settings = options.settings;
  const std::unique_ptr<Stack> stack = MakeProcessStack(context);
  sim::CapturedFrame capture;
  // The stack is observed as released, before the physics acts on it: the prediction
  // must come before the outcome.
  for (int f = 0; f < options.frames; ++f) {
    camera.Capture(world, f, &capture);
    stack->Update(capture.Frame(camera.model().K), kb::GripperState{});
  }
  const Naming naming(stack->believed(), capture.objects);
  StabilityCase c;
  c.pair = pair.name;
  c.axis = axis;
  c.offset_m = offset;
  c.tipping_m = tipping;
  c.in_band = std::abs(offset - tipping) <= options.band_m;
  for (const kb::OnRelation& on : stack->relations().on) {
    if (naming(on.top) == "top" && naming(on.bottom) == "bottom") {
      c.perceived_on = true;
      c.stability = on.stability;
      c.predicted_stable = on.stable;
    }
  }
  const sim::StabilityTruth truth = world.Stability("top", "bottom");
  c.physics_stable = truth.stable;
  c.oracle_consistent = truth.agree();
  return c;
}

StabilityReport EvalStability(const sim::Catalog& catalog, const StabilityEvalOptions& options) {
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument("stability: --jobs must be in [1, 64], got " +
                                std::to_string(options.jobs));
  }
  StabilityReport report;
  StackConfig config;
  for (const std::string& setting : options.settings) SetParam(&config, setting);
  report.threshold = config.rel.stable_min_stability;
  // Every case is a world, a camera and a stack of its own: run on options.jobs threads,
  // taken in order, so that the report is the same for any number of jobs.
  struct CaseSpec {
    const PairSpec* pair;
    char axis;
    double offset_m, tipping_m;
  };
  std::vector<CaseSpec> specs;
  const std::vector<PairSpec> pairs = Pairs();
  for (const PairSpec& pair : pairs) {
    for (const char axis : {'x', 'y'}) {
      const double tipping = axis == 'x' ? pair.bottom_half_x_m : pair.bottom_half_y_m;
      for (int k = 0; k < options.offsets_per_axis; ++k) {
        specs.push_back({&pair, axis, 1.5 * tipping * k / std::max(1, options.offsets_per_axis - 1),
                         tipping});
      }
    }
  }
  const std::function<StabilityCase(int)> work = [&](int i) {
    const CaseSpec& spec = specs[static_cast<std::size_t>(i)];
    return RunCase(catalog, options, config, *spec.pair, spec.axis, spec.offset_m, spec.tipping_m);
  };
  const std::function<void(int, StabilityCase&)> take = [&](int, StabilityCase& c) {
    if (options.on_case) options.on_case(c);
    report.cases.push_back(c);
  };
  RunInOrder(static_cast<int>(specs.size()), options.jobs, work, take);
  for (int t = 0; t <= 18; ++t) {
    const double threshold = 0.05 * t;
    int n = 0, agree = 0;
    for (const StabilityCase& c : report.cases) {
      if (c.in_band) continue;
      ++n;
      const bool predicted = c.perceived_on && c.stability >= threshold;
      agree += predicted == c.physics_stable ? 1 : 0;
    }
    report.threshold_sweep.emplace_back(threshold, n > 0 ? static_cast<double>(agree) / n : 0.0);
  }
  return report;
}

std::string ToJson(const StabilityReport& r) {
  nlohmann::json doc;
  doc["cases"] = r.cases.size();
  doc["agree"] = r.agree();
  doc["outside_band"] = {{"cases", r.outside_band()}, {"agree", r.outside_band_agree()}};
  doc["threshold"] = r.threshold;
  nlohmann::json sweep = nlohmann::json::array();
  for (const auto& [t, a] : r.threshold_sweep) sweep.push_back({{"threshold", t}, {"agreement", a}});
  doc["threshold_sweep"] = sweep;
  nlohmann::json cases = nlohmann::json::array();
  for (const StabilityCase& c : r.cases) {
    cases.push_back({{"pair", c.pair},
                     {"axis", std::string(1, c.axis)},
                     {"offset", c.offset_m},
                     {"tipping", c.tipping_m},
                     {"in_band", c.in_band},
                     {"perceived_on", c.perceived_on},
                     {"stability", c.stability},
                     {"predicted_stable", c.predicted_stable},
                     {"physics_stable", c.physics_stable},
                     {"oracle_consistent", c.oracle_consistent},
                     {"agree", c.agree()}});
  }
  doc["details"] = cases;
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
