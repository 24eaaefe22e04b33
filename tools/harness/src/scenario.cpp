#include "scenecheck/harness/scenario.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "frame_record.h"
#include "scenecheck/harness/session.h"
#include "scenecheck/harness/training.h"
#include "scenecheck/kb/relations.h"
#include "scenecheck/kb/world_model.h"
#include "scenecheck/perception/segmentation.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/ground_truth.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/sensor_faults.h"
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

std::unique_ptr<Stack> MakeStackFor(const sim::SceneDescription& scene, const RunOptions& opts) {
  StackContext context;
  context.scene = scene.path.empty() ? scene.name : scene.path;
  context.config = ConfigFor(scene, opts.settings);
  context.settings = opts.settings;
  return opts.stack ? opts.stack(context) : MakeProcessStack(context);
}

class Runner {
 public:
  Runner(const sim::SceneDescription& scene, const sim::Catalog& catalog, const RunOptions& opts)
      : scene_(scene),
        opts_(opts),
        world_(scene, catalog),
        camera_(sim::SensorOf(scene.robot), sim::MakeOsMesaRenderer()),
        stack_(MakeStackFor(scene, opts)) {
    camera_.SetLight(scene.light);
    result_.scene = scene.name;
  }

  RunResult Run() {
    Begin();
    while (Next()) {
    }
    return Finish();
  }

  /// The scene settles and the robot takes its first look.
  void Begin() {
    world_.Settle();
    if (opts_.initial_frames > 0) Observe(0, opts_.initial_frames);
  }

  int steps_done() const { return next_step_; }
  const RunResult& partial() const { return result_; }

  /// Runs the next step and its expectations; false when every step has run.
  bool Next() {
    if (next_step_ >= static_cast<int>(scene_.steps.size())) return false;
    const int index = ++next_step_;
    const sim::Step& step = scene_.steps[static_cast<std::size_t>(index - 1)];
    if (opts_.on_step) opts_.on_step(index, step);
    try {
      ShiftBeliefs(index);
      Execute(index, step);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(scene_.path + ":" + std::to_string(step.line) + ": step " +
                               std::to_string(index) + " (" + sim::ToString(step.kind) +
                               "): " + e.what());
    }
    Evaluate(index);
    return true;
  }

  /// The result once every step has run: the final PDDL, failures matched with the
  /// expectations, mean timings.
  RunResult Finish() {
    std::vector<int> ids;
    for (const auto& b : stack_->believed()) ids.push_back(b.id);
    result_.pddl = kb::ToPddl(stack_->relations(), ids, naming_.AsFunction(), scene_.name);
    MatchFailures();
    result_.ok = std::all_of(result_.expects.begin(), result_.expects.end(),
                             [](const ExpectRecord& e) { return e.ok; }) &&
                 std::all_of(result_.failures.begin(), result_.failures.end(),
                             [](const FailureRecord& f) { return f.expected; });
    if (result_.timing.frames > 0) {
      StageTiming& t = result_.timing;
      const double n = t.frames;
      for (double* ms : {&t.render_ms, &t.physics_ms, &t.segment_ms, &t.recognise_ms, &t.kb_ms,
                         &t.stack_ms, &t.protocol_ms}) {
        *ms /= n;
      }
      const auto mid = stack_ms_.begin() + static_cast<std::ptrdiff_t>(stack_ms_.size() / 2);
      std::nth_element(stack_ms_.begin(), mid, stack_ms_.end());
      t.stack_median_ms = *mid;
    }
    return std::move(result_);
  }

 private:
  double FramePeriod() const { return 1.0 / camera_.model().rate_hz; }

  void Execute(int index, const sim::Step& step) {
    using K = sim::Step::Kind;
    const int after = step.frames > 0 ? step.frames : kFramesAfterAction;
    const bool robot_action = step.kind == K::kPick || step.kind == K::kUnstack ||
                              step.kind == K::kStack || step.kind == K::kPlace ||
                              step.kind == K::kPutDown || step.kind == K::kDrop ||
                              step.kind == K::kRemove || step.kind == K::kAdd ||
                              step.kind == K::kMove || step.kind == K::kLight;
    if (robot_action) pending_stack_.reset();  // a new action: the last stack is judged no further
    switch (step.kind) {
      case K::kObserve:
        Observe(index, step.frames);
        break;
      case K::kWait:
        Observe(index, static_cast<int>(std::lround(step.seconds / FramePeriod())));
        break;
      case K::kPick:
      case K::kUnstack:
        Grasp(index, step);
        Observe(index, after);
        break;
      case K::kStack:
        StackOnto(index, step);
        Observe(index, after);
        break;
      case K::kPlace:
      case K::kPutDown:
      case K::kDrop:
        Release(index, step);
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
      case K::kPush:
        world_.Push(step.object, step.impulse_Ns, step.at_height_m);
        Observe(index, after);
        break;
      case K::kBump:
        world_.Bump(step.velocity_mps, step.duration_s);
        Observe(index, after);
        break;
      case K::kSlip:
        // The gripper lets go while carrying: the object falls from where it is carried.
        // The gripper senses that it closed on nothing (the KB is told), and whatever the
        // scene asks of the lost object next is a failed action, not bad input.
        if (!world_.held() || *world_.held() != step.object) {
          throw std::runtime_error("cannot slip '" + step.object + "': the gripper " +
                                   (world_.held() ? "holds '" + *world_.held() + "'"
                                                  : std::string("is empty")));
        }
        world_.DropHeld();
        robot_failed_ = true;
        Observe(index, after);
        break;
      case K::kDropFrames:
        // The driver loses frames: time passes, nothing reaches the stack.
        for (int k = 0; k < step.dropped_frames; ++k) {
          world_.Advance(FramePeriod());
          ++frame_index_;
        }
        break;
      case K::kDepthHoles:
        hole_fraction_ = step.hole_fraction;
        Observe(index, after);
        hole_fraction_ = 0.0;
        break;
      case K::kCameraError:
        camera_error_ = sim::CameraError(step.camera_error_rad[0], step.camera_error_rad[1],
                                         step.camera_error_rad[2]);
        Observe(index, after);
        break;
      case K::kOdometryDrift:
        believed_from_true_ =
            sim::OdometryDrift(world_.X_WB(), step.drift_xy_m, step.drift_yaw_rad) *
            believed_from_true_;
        Observe(index, after);
        break;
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

  // --- The robot acts on its belief ----------------------------------------------------
  //
  // The scene names objects by id, as an operator pointing at them would: the harness
  // maps an id to the KB object its naming gives it once, and keeps that KB object while
  // the KB keeps it (then points again). From there on only the KB's pose is used: the
  // gripper goes where the KB believes the object is, closes on what is physically
  // there (sim::World::GraspAt), and tells the KB its own pose. A grasp that misses, or
  // a stack that falls, is a failed action with the KB's state before it (eq. 1).

  /// The KB object the operator points at for scene id `id`, or nothing.
  const kb::ObjectBelief* Pointed(const std::string& id) {
    const std::vector<kb::ObjectBelief>& believed = stack_->believed();
    if (auto it = pointed_.find(id); it != pointed_.end()) {
      for (const auto& b : believed) {
        if (b.id == it->second) return &b;
      }
      pointed_.erase(it);  // the KB dropped it (or merged it into another): point again
    }
    for (const auto& b : believed) {
      if (naming_(b.id) == id) {
        pointed_[id] = b.id;
        return &b;
      }
    }
    return nullptr;
  }

  /// The KB's belief of what the gripper holds, if any.
  const kb::ObjectBelief* HeldBelief() const {
    for (const auto& b : stack_->believed()) {
      if (b.held) return &b;
    }
    return nullptr;
  }

  void Fail(int index, const std::string& kind, const std::string& detail) {
    FailureRecord f;
    f.step = index;
    f.kind = kind;
    f.detail = detail;
    f.context = last_believed_;
    result_.failures.push_back(std::move(f));
    robot_failed_ = true;
  }

  void Grasp(int index, const sim::Step& step) {
    // What the scene asks must be possible in the world it describes (else bad input);
    // whether the robot manages it is the experiment.
    if (world_.held() && !robot_failed_) {
      throw std::runtime_error("cannot pick '" + step.object + "': the gripper already holds '" +
                               *world_.held() + "'");
    }
    for (const std::string& f : world_.TrueFacts()) {
      if (f.rfind("on(", 0) == 0 && f.substr(f.find(',') + 1) == step.object + ")") {
        throw std::runtime_error("cannot pick '" + step.object + "': '" +
                                 f.substr(3, f.find(',') - 3) + "' is on it");
      }
    }
    if (world_.held()) {
      Fail(index, "GraspFailure", "the gripper still holds '" + *world_.held() + "'");
      return;
    }
    const kb::ObjectBelief* b = Pointed(step.object);
    if (b == nullptr) {
      Fail(index, "GraspFailure", "the KB believes in no object '" + step.object + "' to point at");
      return;
    }
    const Eigen::Vector3d p = ToTrue(b->box_W.center_W);
    const sim::GraspOutcome g = world_.GraspAt(p, ToTrueYaw(b->box_W.yaw_rad));
    arm_p_W_ = p;  // the gripper closed here, by its own kinematics
    if (!g.grasped) {
      Fail(index, "GraspFailure", g.reason + " where the KB believes '" + step.object + "' is");
    } else if (*g.grasped != step.object) {
      Fail(index, "GraspFailure",
           "the gripper took '" + *g.grasped + "' where the KB believes '" + step.object + "' is");
    }
  }

  /// True when the hand holds something to put somewhere; when an earlier failure of
  /// the robot emptied it, the action fails; when the scene never filled it, bad input.
  bool HandFull(int index, const sim::Step& step, const char* kind) {
    if (world_.held()) {
      if (step.kind != sim::Step::Kind::kDrop && *world_.held() != step.object && !robot_failed_) {
        throw std::runtime_error("the gripper holds '" + *world_.held() + "', not '" +
                                 step.object + "'");
      }
      return true;
    }
    if (!robot_failed_) throw std::runtime_error("the gripper is empty");
    Fail(index, kind, "the gripper is empty");
    return false;
  }

  void StackOnto(int index, const sim::Step& step) {
    if (!HandFull(index, step, "StackFailure")) return;
    const kb::ObjectBelief* onto = Pointed(step.onto);
    if (onto == nullptr) {
      Fail(index, "StackFailure", "the KB believes in no object '" + step.onto + "' to stack onto");
      return;
    }
    // The gripper holds the object's believed centre: it goes to the believed top of the
    // target (+ the offset, in its believed frame), turned to its believed yaw.
    const kb::ObjectBelief* held = HeldBelief();
    const double half_height = held ? 0.5 * held->box_W.size_m.z() : 0.0;
    const kb::OrientedBox& box = onto->box_W;
    const Eigen::Vector2d off = Eigen::Rotation2Dd(box.yaw_rad) * step.offset_m;
    const Eigen::Vector3d p(box.center_W.x() + off.x(), box.center_W.y() + off.y(),
                            box.center_W.z() + 0.5 * box.size_m.z() + half_height);
    PendingStack pending;
    pending.step = index;
    pending.object = *world_.held();
    pending.onto = step.onto;
    pending.context = last_believed_;
    arm_p_W_ = world_.ReleaseHeldAt(ToTrue(p), ToTrueYaw(box.yaw_rad));
    pending.release_t = world_.time_s();
    pending_stack_ = pending;
  }

  void Release(int index, const sim::Step& step) {
    using K = sim::Step::Kind;
    if (!HandFull(index, step, "PlaceFailure")) return;
    if (step.kind == K::kDrop) {  // the gripper opens where it is
      world_.DropHeld();
      arm_p_W_ = world_.gripper_p_W();
      return;
    }
    if (step.kind == K::kPutDown) {  // back to where it closed
      arm_p_W_ = world_.ReleaseHeldAt(world_.grasp_p_W(), world_.grasp_yaw_rad());
      return;
    }
    const kb::ObjectBelief* held = HeldBelief();
    const double half_height = held ? 0.5 * held->box_W.size_m.z() : 0.0;
    arm_p_W_ = world_.ReleaseHeldAt(ToTrue(step.xyz_m + Eigen::Vector3d(0, 0, half_height)),
                                    world_.grasp_yaw_rad());
  }

  void ShiftBeliefs(int index) {
    for (const BeliefShift& s : opts_.belief_shifts) {
      if (s.before_step != index) continue;
      const kb::ObjectBelief* b = Pointed(s.object);
      if (b == nullptr) {
        throw std::runtime_error("belief shift: the KB believes in no object '" + s.object + "'");
      }
      stack_->Displace(b->id, s.delta_m);
    }
  }

  // The robot's world frame is the true one until an odometry drift: then what it sees
  // at a true point p it places at believed_from_true_ * p, and where it sends its arm
  // in its own frame the arm truly goes to the inverse.
  Eigen::Vector3d ToTrue(const Eigen::Vector3d& p_believed) const {
    return believed_from_true_.inverse() * p_believed;
  }
  double ToTrueYaw(double yaw_believed) const {
    const Eigen::Matrix3d R = believed_from_true_.linear();
    return yaw_believed - std::atan2(R(1, 0), R(0, 0));
  }

  /// The sensor faults of the running step, on the frame the stack is about to get.
  perception::RgbdFrame SensedFrame() {
    if (hole_fraction_ > 0.0) {
      sim::DropDepthInBlobs(&capture_.images.depth, hole_fraction_,
                            sim::SeedFor(scene_.seed, frame_index_, sim::RandomPurpose::kDepthHoles));
    }
    const perception::RgbdFrame exact = capture_.Frame(camera_.model().K);
    if (camera_error_.isApprox(Eigen::Isometry3d::Identity()) &&
        believed_from_true_.isApprox(Eigen::Isometry3d::Identity())) {
      return exact;
    }
    return perception::RgbdFrame(exact.rgb(), exact.depth(), exact.K(),
                                 believed_from_true_ * exact.X_WC() * camera_error_,
                                 exact.stamp_s(), exact.index());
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
    const perception::RgbdFrame frame = SensedFrame();
    if (opts_.on_sensed) opts_.on_sensed(frame);

    kb::GripperState gripper;
    gripper.holding = world_.held().has_value();
    // The arm's own kinematics: where the gripper closed or opened in the last action,
    // then where it carries its load.
    gripper.p_W = believed_from_true_ * arm_p_W_.value_or(world_.gripper_p_W());
    arm_p_W_.reset();
    stack_->Update(frame, gripper);
    result_.timing.segment_ms += stack_->last_timing().segment_ms;
    result_.timing.recognise_ms += stack_->last_timing().recognise_ms;
    result_.timing.kb_ms += stack_->last_timing().kb_ms;
    result_.timing.stack_ms += stack_->last_timing().total_ms;
    stack_ms_.push_back(stack_->last_timing().total_ms);
    result_.timing.protocol_ms += stack_->last_timing().protocol_ms;
    ++result_.timing.frames;

    // Name KB objects after the true objects they match (the harness alone sees both).
    naming_ = Naming(stack_->believed(), InBelievedFrame(capture_.objects));
    std::vector<std::string> truth = capture_.facts;
    AddTrueStability(&truth);
    // near has no physical definition: eq. 9 itself is the truth, on the true shapes.
    for (std::string& f : sim::TrueNearFacts(capture_.objects, truth)) truth.push_back(std::move(f));
    std::sort(truth.begin(), truth.end());
    FrameRecord rec =
        MakeFrameRecord(step, *stack_, naming_, capture_, std::move(truth), world_.time_s());
    last_believed_ = rec.believed;
    last_missing_ = rec.missing;
    last_unexpected_ = rec.unexpected;
    CheckPendingStack(rec);
    if (opts_.on_frame) opts_.on_frame(rec);
    if (opts_.on_capture) opts_.on_capture(rec, capture_, camera_.model().K);
    if (opts_.keep_frames) result_.frames.push_back(std::move(rec));
    ++frame_index_;
  }

  /// The true objects where the robot's frame has them (after an odometry drift), to
  /// name its beliefs by.
  std::vector<sim::ObjectState> InBelievedFrame(std::vector<sim::ObjectState> objects) const {
    if (believed_from_true_.isApprox(Eigen::Isometry3d::Identity())) return objects;
    for (sim::ObjectState& o : objects) {
      o.X_WO = believed_from_true_ * o.X_WO;
      o.p_W_center = believed_from_true_ * o.p_W_center;
    }
    return objects;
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
      for (const sim::StabilityTruth& s : world_.Stabilities(on)) {
        stability_verdicts_.push_back(s.stable);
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
      FailureRecord f;
      f.step = pending_stack_->step;
      f.kind = "StackFailure";
      f.detail = "'" + pending_stack_->object + "' is not on '" + pending_stack_->onto + "' " +
                 std::to_string(kStackCheckDelayS).substr(0, 3) + " s after release";
      f.context = pending_stack_->context;
      result_.failures.push_back(std::move(f));
      robot_failed_ = true;
      pending_stack_.reset();
    }
  }

  /// Marks the failed actions that the scene's `failed` expectations name (a stack is
  /// judged some frames after its step, so this waits for the end of the run).
  void MatchFailures() {
    for (ExpectRecord& r : result_.expects) {
      const sim::Expectation& e = scene_.expects[static_cast<std::size_t>(r.index)];
      for (const std::string& kind : e.failed) {
        bool found = false;
        for (FailureRecord& f : result_.failures) {
          if (f.kind == kind && (e.at_end || f.step == e.after_step)) found = f.expected = true;
        }
        if (!found) r.not_failed.push_back(kind);
      }
      r.ok = r.ok && r.not_failed.empty();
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
      // agrees: belief equals truth on these predicates (facts of objects the KB alone
      // believes in included, which no scene id can name).
      const std::set<std::string> agrees(e.agrees.begin(), e.agrees.end());
      for (const auto& f : last_missing_) {
        if (agrees.count(PredicateOf(f)) > 0) r.missing.push_back(f);
      }
      for (const auto& f : last_unexpected_) {
        if (agrees.count(PredicateOf(f)) > 0) r.unexpected.push_back(f);
      }
      for (auto* v : {&r.missing, &r.unexpected}) {
        std::sort(v->begin(), v->end());
        v->erase(std::unique(v->begin(), v->end()), v->end());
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
  std::unique_ptr<Stack> stack_;
  int next_step_ = 0;  ///< steps run so far
  Naming naming_{{}, {}};
  sim::CapturedFrame capture_;
  int frame_index_ = 0;
  std::vector<std::string> last_believed_;
  std::vector<std::string> last_missing_, last_unexpected_;  // of the last frame, vs truth
  std::optional<PendingStack> pending_stack_;
  std::optional<Eigen::Vector3d> arm_p_W_;  // gripper position of the last arm action
  double hole_fraction_ = 0.0;               // depth_holes of the running step
  Eigen::Isometry3d camera_error_ = Eigen::Isometry3d::Identity();        // camera_error
  Eigen::Isometry3d believed_from_true_ = Eigen::Isometry3d::Identity();  // odometry_drift
  std::map<std::string, int> pointed_;     // scene id -> KB id the operator pointed at
  bool robot_failed_ = false;              // an action of the robot has failed
  // The last true stability verdicts and what they were judged on.
  std::vector<std::pair<std::string, std::string>> stability_on_;
  std::vector<std::pair<std::string, Eigen::Vector3d>> stability_poses_;
  std::vector<bool> stability_verdicts_;
  RunResult result_;
  std::vector<double> stack_ms_;  // each frame's stack update, for the median
};

}  // namespace

bool IsComparedFact(const std::string& fact) {
  static const std::set<std::string> compared{"on",      "on_table",  "on_ground", "clear",
                                              "holding", "handempty", "stable",    "near"};
  return compared.count(PredicateOf(fact)) > 0;
}

StackConfig ConfigFor(const sim::SceneDescription& scene, const std::vector<std::string>& settings) {
  StackConfig config;
  for (const sim::StackSetting& s : scene.stack) {
    try {
      SetParam(&config, s.name, s.value);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(scene.path + ":" + std::to_string(s.line) + ": stack: " + e.what());
    }
  }
  for (const std::string& s : settings) SetParam(&config, s);
  return config;
}

RunResult RunScenario(const sim::SceneDescription& scene, const sim::Catalog& catalog,
                      const RunOptions& options) {
  Runner runner(scene, catalog, options);
  return runner.Run();
}

// --- Session ----------------------------------------------------------------------------

namespace {

std::string CatalogPath(const std::string& data_dir) {
  return data_dir.empty() ? sim::Catalog::DefaultPath() : data_dir + "/meshes/catalog.yaml";
}

std::string CamerasPath(const std::string& data_dir) {
  return data_dir.empty() ? sim::SensorPresets::DefaultPath() : data_dir + "/sim/cameras.yaml";
}

/// The process's recogniser is loaded from the session's catalog; sessions of the same
/// catalog share it (configuring anew would load it again).
void UseCatalogForRecognition(const SessionOptions& options) {
  RecognitionConfig config = RecognitionConfiguration();
  const std::string catalog = CatalogPath(options.data_dir);
  const std::string current =
      config.catalog_path.empty() ? sim::Catalog::DefaultPath() : config.catalog_path;
  if (config.enabled == options.recognition && current == catalog) return;
  config.enabled = options.recognition;
  config.catalog_path = catalog;
  ConfigureRecognition(config);
}

}  // namespace

sim::Catalog LoadCatalog(const std::string& data_dir) {
  return sim::Catalog::Load(CatalogPath(data_dir));
}

struct Session::Impl {
  Impl(sim::SceneDescription s, sim::Catalog c, SessionOptions o)
      : options(std::move(o)),
        catalog(std::move(c)),
        scene(std::move(s)),
        runner(scene, catalog, options.run) {
    runner.Begin();
  }
  SessionOptions options;
  sim::Catalog catalog;
  sim::SceneDescription scene;
  Runner runner;
  std::optional<RunResult> result;
};

Session::Session(const std::string& scene_file, SessionOptions options) {
  UseCatalogForRecognition(options);
  sim::Catalog catalog = LoadCatalog(options.data_dir);
  sim::SceneDescription scene = sim::LoadScene(
      scene_file, catalog, sim::SensorPresets::Load(CamerasPath(options.data_dir)));
  options.run.keep_frames = true;
  impl_ = std::make_unique<Impl>(std::move(scene), std::move(catalog), std::move(options));
}

Session::Session(sim::SceneDescription scene, SessionOptions options) {
  UseCatalogForRecognition(options);
  sim::Catalog catalog = LoadCatalog(options.data_dir);
  if (!scene.robot.sensor) {
    scene.robot.sensor = sim::SensorPresets::Load(CamerasPath(options.data_dir)).Get(scene.robot.camera);
  }
  sim::ValidateScene(scene, catalog);
  options.run.keep_frames = true;
  impl_ = std::make_unique<Impl>(std::move(scene), std::move(catalog), std::move(options));
}

Session::~Session() = default;

const sim::SceneDescription& Session::scene() const { return impl_->scene; }
int Session::steps() const { return static_cast<int>(impl_->scene.steps.size()); }
int Session::steps_done() const { return impl_->runner.steps_done(); }

bool Session::Step() { return !impl_->result && impl_->runner.Next(); }

const std::vector<FrameRecord>& Session::frames() const {
  return impl_->result ? impl_->result->frames : impl_->runner.partial().frames;
}

const RunResult& Session::Finish() {
  if (!impl_->result) {
    while (impl_->runner.Next()) {
    }
    impl_->result = impl_->runner.Finish();
  }
  return *impl_->result;
}

}  // namespace scenecheck::harness
