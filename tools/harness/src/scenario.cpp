#include "scenecheck/harness/scenario.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>

#include "stack_under_test.h"
#include "scenecheck/kb/relations.h"
#include "scenecheck/kb/world_model.h"
#include "scenecheck/perception/segmentation.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::harness {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Base motion speeds of the robot while it turns or drives (observing as it goes).
constexpr double kTurnRateRps = 0.6;
constexpr double kDriveSpeedMps = 0.3;
/// Frames observed after an action step when the scene gives no `observe`.
constexpr int kFramesAfterAction = 1;
/// A stacked object that is no longer on its target this long after release has fallen.
constexpr double kStackCheckDelayS = 0.3;

std::string PredicateOf(const std::string& fact) { return fact.substr(0, fact.find('(')); }

class Runner {
 public:
  Runner(const sim::SceneDescription& scene, const sim::Catalog& catalog, const RunOptions& opts)
      : scene_(scene),
        opts_(opts),
        world_(scene, catalog),
        camera_(sim::SensorOf(scene.robot), sim::MakeOsMesaRenderer()) {
    camera_.SetLight(scene.light);
    result_.scene = scene.name;
  }

  RunResult Run() {
    world_.Settle();
    if (opts_.initial_frames > 0) Observe(0, opts_.initial_frames);
    for (std::size_t i = 0; i < scene_.steps.size(); ++i) {
      const int index = static_cast<int>(i) + 1;
      const sim::Step& step = scene_.steps[i];
      if (opts_.on_step) opts_.on_step(index, step);
      try {
        Execute(index, step);
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(scene_.path + ":" + std::to_string(step.line) + ": step " +
                                 std::to_string(index) + " (" + sim::ToString(step.kind) +
                                 "): " + e.what());
      }
      Evaluate(index);
    }
    std::vector<int> ids;
    for (const auto& b : stack_.believed()) ids.push_back(b.id);
    result_.pddl = kb::ToPddl(stack_.relations(), ids, naming_.AsFunction(), scene_.name);
    result_.ok = std::all_of(result_.expects.begin(), result_.expects.end(),
                             [](const ExpectRecord& e) { return e.ok; });
    if (result_.timing.frames > 0) {
      const double n = result_.timing.frames;
      result_.timing.render_ms /= n;
      result_.timing.physics_ms /= n;
      result_.timing.segment_ms /= n;
      result_.timing.recognise_ms /= n;
      result_.timing.kb_ms /= n;
    }
    return std::move(result_);
  }

 private:
  double FramePeriod() const { return 1.0 / camera_.model().rate_hz; }

  void Execute(int index, const sim::Step& step) {
    using K = sim::Step::Kind;
    const int after = step.frames > 0 ? step.frames : kFramesAfterAction;
    if (step.kind != K::kObserve && step.kind != K::kWait && step.kind != K::kTurn &&
        step.kind != K::kDrive) {
      pending_stack_.reset();  // a new action: the last stack is judged no further
    }
    switch (step.kind) {
      case K::kObserve:
        Observe(index, step.frames);
        break;
      case K::kWait:
        Observe(index, static_cast<int>(std::lround(step.seconds / FramePeriod())));
        break;
      case K::kPick:
      case K::kUnstack:
        arm_p_W_ = world_.Object(step.object).p_W_center;  // the gripper closes here
        world_.Pick(step.object);
        Observe(index, after);
        break;
      case K::kStack: {
        PendingStack p;
        p.step = index;
        p.object = step.object;
        p.onto = step.onto;
        p.context = last_believed_;
        world_.StackHeld(step.onto, step.offset_m);
        arm_p_W_ = world_.Object(step.object).p_W_center;  // ... and opens here
        p.release_t = world_.time_s();
        pending_stack_ = p;
        Observe(index, after);
        break;
      }
      case K::kPlace:
        ReleaseHeld([&] { world_.PlaceHeld(step.xyz_m); });
        Observe(index, after);
        break;
      case K::kPutDown:
        ReleaseHeld([&] { world_.PutDownHeld(); });
        Observe(index, after);
        break;
      case K::kDrop:
        ReleaseHeld([&] { world_.DropHeld(); });
        Observe(index, after);
        break;
      case K::kRemove:
        world_.Remove(step.object);
        Observe(index, after);
        break;
      case K::kAdd:
        world_.Add(*step.added);
        world_.Settle();
        Observe(index, after);
        break;
      case K::kMove:
        world_.Move(step.object, step.xyz_m);
        world_.Settle();
        Observe(index, after);
        break;
      case K::kLight:
        camera_.SetLight(step.light);  // resolved at load: {light: s} or {light: {...}}
        Observe(index, after);
        break;
      case K::kTurn: {
        const double per_frame = kTurnRateRps * FramePeriod();
        const int n = std::max(1, static_cast<int>(std::ceil(std::abs(step.angle_rad) / per_frame)));
        const double yaw0 = world_.base_yaw_rad();
        for (int k = 1; k <= n; ++k) {
          world_.SetBase(world_.base_xy_m(), yaw0 + step.angle_rad * k / n);
          Observe(index, 1);
        }
        break;
      }
      case K::kDrive: {
        const double per_frame = kDriveSpeedMps * FramePeriod();
        const int n = std::max(1, static_cast<int>(std::ceil(std::abs(step.distance_m) / per_frame)));
        const Eigen::Vector2d xy0 = world_.base_xy_m();
        const double yaw = world_.base_yaw_rad();
        const Eigen::Vector2d dir(std::cos(yaw), std::sin(yaw));
        for (int k = 1; k <= n; ++k) {
          world_.SetBase(xy0 + dir * (step.distance_m * k / n), yaw);
          Observe(index, 1);
        }
        break;
      }
    }
  }

  /// Carries out a release and notes where the gripper opened (the object's centre).
  void ReleaseHeld(const std::function<void()>& release) {
    const std::optional<std::string> held = world_.held();
    release();
    if (held) arm_p_W_ = world_.Object(*held).p_W_center;
  }

  void Observe(int step, int frames) {
    for (int k = 0; k < frames; ++k) ObserveOne(step);
  }

  void ObserveOne(int step) {
    auto t0 = Clock::now();
    world_.Advance(FramePeriod());
    result_.timing.physics_ms += MsSince(t0);

    t0 = Clock::now();
    camera_.Capture(world_, frame_index_, &capture_);
    result_.timing.render_ms += MsSince(t0);
    const perception::RgbdFrame frame = capture_.Frame(camera_.model().K);

    kb::GripperState gripper;
    gripper.holding = world_.held().has_value();
    // The arm's own kinematics: where the gripper closed or opened in the last action,
    // then where it carries its load.
    gripper.p_W = arm_p_W_.value_or(world_.gripper_p_W());
    arm_p_W_.reset();
    stack_.Update(frame, gripper);
    result_.timing.segment_ms += stack_.last_timing().segment_ms;
    result_.timing.recognise_ms += stack_.last_timing().recognise_ms;
    result_.timing.kb_ms += stack_.last_timing().kb_ms;
    ++result_.timing.frames;

    // Name KB objects after the true objects they match (the harness alone sees both).
    naming_ = Naming(stack_.believed(), capture_.objects);
    std::vector<std::string> truth = capture_.facts;
    AddTrueStability(&truth);
    AddTrueNear(capture_.objects, &truth);
    FrameRecord rec =
        MakeFrameRecord(step, stack_, naming_, capture_, std::move(truth), world_.time_s());
    last_believed_ = rec.believed;
    CheckPendingStack(rec);
    if (opts_.on_frame) opts_.on_frame(rec);
    if (opts_.on_capture) opts_.on_capture(rec, capture_, camera_.model().K);
    result_.frames.push_back(std::move(rec));
    ++frame_index_;
  }

  /// Adds near(a,b) by the paper's eq. 9 applied to the true boxes: centre distance
  /// within the sum of the sizes in each world axis, and no on either way. (Near has no
  /// physical definition; the rule itself is the truth, applied to true geometry.)
  static void AddTrueNear(const std::vector<sim::ObjectState>& objects,
                          std::vector<std::string>* truth) {
    std::vector<Eigen::Vector3d> extent;  // world-axis extent of each (yawed) box
    for (const auto& o : objects) extent.push_back(o.X_WO.linear().cwiseAbs() * o.size_m);
    const std::set<std::string> facts(truth->begin(), truth->end());
    for (std::size_t i = 0; i < objects.size(); ++i) {
      for (std::size_t k = i + 1; k < objects.size(); ++k) {
        if (objects[i].held || objects[k].held) continue;
        const Eigen::Vector3d d = (objects[i].p_W_center - objects[k].p_W_center).cwiseAbs();
        if (((extent[i] + extent[k]) - d).minCoeff() < 0.0) continue;
        const std::string& a = std::min(objects[i].id, objects[k].id);
        const std::string& b = std::max(objects[i].id, objects[k].id);
        if (facts.count("on(" + a + "," + b + ")") || facts.count("on(" + b + "," + a + ")")) {
          continue;
        }
        truth->push_back("near(" + a + "," + b + ")");
      }
    }
    std::sort(truth->begin(), truth->end());
  }

  /// Adds stable(a,b) for each true on(a,b) that the oracle judges stable by forward
  /// simulation. Judging costs a few ms per stack, so verdicts are kept while the
  /// objects stay where they were (within 1 mm) and the on facts are unchanged.
  void AddTrueStability(std::vector<std::string>* truth) {
    std::vector<std::pair<std::string, std::string>> on;
    for (const std::string& f : *truth) {
      if (f.rfind("on(", 0) != 0) continue;
      const auto comma = f.find(',');
      on.emplace_back(f.substr(3, comma - 3), f.substr(comma + 1, f.size() - comma - 2));
    }
    bool fresh = on == stability_on_ && capture_.objects.size() == stability_poses_.size();
    for (std::size_t i = 0; fresh && i < capture_.objects.size(); ++i) {
      fresh = capture_.objects[i].id == stability_poses_[i].first &&
              (capture_.objects[i].p_W_center - stability_poses_[i].second).norm() < 0.001;
    }
    if (!fresh) {
      stability_on_ = on;
      stability_poses_.clear();
      for (const auto& o : capture_.objects) stability_poses_.emplace_back(o.id, o.p_W_center);
      stability_verdicts_.clear();
      for (const auto& [top, bottom] : on) {
        stability_verdicts_.push_back(world_.Stability(top, bottom).stable);
      }
    }
    for (std::size_t i = 0; i < on.size(); ++i) {
      if (stability_verdicts_[i]) {
        truth->push_back("stable(" + on[i].first + "," + on[i].second + ")");
      }
    }
    std::sort(truth->begin(), truth->end());
  }

  void CheckPendingStack(const FrameRecord& rec) {
    if (!pending_stack_ || world_.time_s() - pending_stack_->release_t < kStackCheckDelayS) return;
    const std::string on = "on(" + pending_stack_->object + "," + pending_stack_->onto + ")";
    if (std::find(rec.truth.begin(), rec.truth.end(), on) == rec.truth.end()) {
      result_.failures.push_back({pending_stack_->step, "StackFailure", pending_stack_->context});
      pending_stack_.reset();
    }
  }

  void Evaluate(int step_index) {
    for (std::size_t i = 0; i < scene_.expects.size(); ++i) {
      const sim::Expectation& e = scene_.expects[i];
      if (e.after_step != step_index) continue;
      ExpectRecord r;
      r.index = static_cast<int>(i);
      r.line = e.line;
      r.after_step = e.after_step;
      const std::set<std::string> believed(last_believed_.begin(), last_believed_.end());
      for (const auto& f : e.holds) {
        if (believed.count(f) == 0) r.missing.push_back(f);
      }
      for (const auto& f : e.absent) {
        if (believed.count(f) > 0) r.unexpected.push_back(f);
      }
      r.ok = r.missing.empty() && r.unexpected.empty();
      result_.expects.push_back(std::move(r));
    }
  }

  struct PendingStack {
    int step = 0;
    std::string object, onto;
    std::vector<std::string> context;
    double release_t = 0.0;
  };

  const sim::SceneDescription& scene_;
  const RunOptions& opts_;
  sim::World world_;
  sim::RgbdCamera camera_;
  StackUnderTest stack_;
  Naming naming_{{}, {}};
  sim::CapturedFrame capture_;
  int frame_index_ = 0;
  std::vector<std::string> last_believed_;
  std::optional<PendingStack> pending_stack_;
  std::optional<Eigen::Vector3d> arm_p_W_;  // gripper position of the last arm action
  // The last true stability verdicts and what they were judged on.
  std::vector<std::pair<std::string, std::string>> stability_on_;
  std::vector<std::pair<std::string, Eigen::Vector3d>> stability_poses_;
  std::vector<bool> stability_verdicts_;
  RunResult result_;
};

}  // namespace

bool IsComparedFact(const std::string& fact) {
  static const std::set<std::string> compared{"on",      "on_table",  "on_ground", "clear",
                                              "holding", "handempty", "stable",    "near"};
  return compared.count(PredicateOf(fact)) > 0;
}

RunResult RunScenario(const sim::SceneDescription& scene, const sim::Catalog& catalog,
                      const RunOptions& options) {
  Runner runner(scene, catalog, options);
  return runner.Run();
}

}  // namespace scenecheck::harness
