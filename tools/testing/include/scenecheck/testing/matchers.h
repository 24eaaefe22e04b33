#pragma once
// GoogleTest matchers for scenario tests over a run's trace (harness::RunResult, e.g.
// Session::Finish(), or the frames so far, Session::frames()):
//
//   EXPECT_THAT(trace, Believes("on(b,c)").AfterStep(3));
//   EXPECT_THAT(trace, Not(Believes("on(a,b)")));            // in the last frame
//   EXPECT_THAT(trace, HoldsThroughout("on_table(c)"));       // believed in every frame
//   EXPECT_THAT(trace, HoldsThroughout("on(b,c)").FromStep(3));
//   EXPECT_THAT(trace, AgreesWithTruthFrom(40));              // frames 40 on: belief == truth
//
// Facts are written as the harness names them: objects by the scene's ids where the
// stack's objects match true ones ("on(b,c)"), else "kb<id>". A failure says which frame.

#include <algorithm>
#include <climits>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>

#include "scenecheck/harness/scenario.h"

namespace scenecheck::testing {

/// Frames of a trace: all, those of one step, from a step on, or the last of a step.
class FrameSpan {
 public:
  static FrameSpan All() { return FrameSpan(0, INT_MAX, false, "every frame"); }
  static FrameSpan Last() { return FrameSpan(INT_MIN, INT_MIN, true, "the last frame"); }
  static FrameSpan EndOfStep(int step) {
    return FrameSpan(step, step, true, "the last frame of step " + std::to_string(step));
  }
  static FrameSpan Steps(int first, int last, std::string words) {
    return FrameSpan(first, last, false, std::move(words));
  }

  /// The frames of `frames` in the span (pointers into it).
  std::vector<const harness::FrameRecord*> Of(const std::vector<harness::FrameRecord>& frames) const {
    std::vector<const harness::FrameRecord*> out;
    if (first_step_ == INT_MIN) {
      if (!frames.empty()) out.push_back(&frames.back());
      return out;
    }
    for (const harness::FrameRecord& f : frames) {
      if (f.step >= first_step_ && f.step <= last_step_) out.push_back(&f);
    }
    if (last_only_ && out.size() > 1) out.erase(out.begin(), out.end() - 1);
    return out;
  }
  const std::string& words() const { return words_; }

 private:
  FrameSpan(int first, int last, bool last_only, std::string words)
      : first_step_(first), last_step_(last), last_only_(last_only), words_(std::move(words)) {}
  int first_step_, last_step_;
  bool last_only_;
  std::string words_;
};

namespace internal {

inline const std::vector<harness::FrameRecord>& FramesOf(const harness::RunResult& r) {
  return r.frames;
}
inline const std::vector<harness::FrameRecord>& FramesOf(
    const std::vector<harness::FrameRecord>& frames) {
  return frames;
}

inline bool BelievedIn(const harness::FrameRecord& f, const std::string& fact) {
  return std::find(f.believed.begin(), f.believed.end(), fact) != f.believed.end();
}

inline std::string Listed(const std::vector<std::string>& facts) {
  std::string out;
  for (const std::string& f : facts) out += (out.empty() ? "" : " ") + f;
  return out.empty() ? "nothing" : out;
}

/// A matcher over a trace by frame span; Derived says what holds of one frame and
/// whether it must hold in every frame of the span (or in the single frame it names).
template <typename Derived>
class TraceMatcher {
 public:
  template <typename Trace>
  bool MatchAndExplain(const Trace& trace, ::testing::MatchResultListener* listener) const {
    const auto frames = self().span().Of(FramesOf(trace));
    if (frames.empty()) {
      *listener << "the trace has no frame in " << self().span().words();
      return false;
    }
    for (const harness::FrameRecord* f : frames) {
      if (!self().HoldsIn(*f)) {
        *listener << "not in frame " << f->frame << " (step " << f->step << "), which believes "
                  << Listed(f->believed);
        return false;
      }
    }
    *listener << "in " << frames.size() << " frame(s) of " << self().span().words();
    return true;
  }
  template <typename Trace>
  operator ::testing::Matcher<Trace>() const {  // NOLINT: a matcher converts implicitly
    return ::testing::MakePolymorphicMatcher(self());
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace internal

namespace internal {

/// A fact believed in every frame of a span; Derived adds the modifiers that name it.
template <typename Derived>
class FactMatcher : public TraceMatcher<Derived> {
 public:
  FactMatcher(std::string fact, FrameSpan span) : fact_(std::move(fact)), span_(std::move(span)) {}

  bool HoldsIn(const harness::FrameRecord& f) const { return BelievedIn(f, fact_); }
  const FrameSpan& span() const { return span_; }
  void DescribeTo(std::ostream* os) const { *os << "believes " << fact_ << " in " << span_.words(); }
  void DescribeNegationTo(std::ostream* os) const {
    *os << "does not believe " << fact_ << " in " << span_.words();
  }

 protected:
  Derived With(FrameSpan span) const {
    Derived d = static_cast<const Derived&>(*this);
    d.span_ = std::move(span);
    return d;
  }

 private:
  std::string fact_;
  FrameSpan span_;
};

}  // namespace internal

/// The fact is believed in the last frame, or in the frame a modifier names.
class Believes : public internal::FactMatcher<Believes> {
 public:
  explicit Believes(std::string fact) : FactMatcher(std::move(fact), FrameSpan::Last()) {}
  /// ... in the last frame of step `step` (1-based; 0 is the first look).
  Believes AfterStep(int step) const { return With(FrameSpan::EndOfStep(step)); }
  /// ... in every frame of step `step`.
  Believes DuringStep(int step) const {
    return With(FrameSpan::Steps(step, step, "every frame of step " + std::to_string(step)));
  }
};

/// The fact is believed in every frame of the trace, or of the steps a modifier names.
class HoldsThroughout : public internal::FactMatcher<HoldsThroughout> {
 public:
  explicit HoldsThroughout(std::string fact) : FactMatcher(std::move(fact), FrameSpan::All()) {}
  HoldsThroughout FromStep(int step) const {
    return With(FrameSpan::Steps(step, INT_MAX, "every frame from step " + std::to_string(step)));
  }
  HoldsThroughout Steps(int first, int last) const {
    return With(FrameSpan::Steps(first, last, "every frame of steps " + std::to_string(first) +
                                                  "-" + std::to_string(last)));
  }
};

/// From frame `frame` (FrameRecord::frame) on, every compared fact believed is true and
/// every true one believed.
class AgreesWithTruthFrom {
 public:
  explicit AgreesWithTruthFrom(int frame) : frame_(frame) {}
  /// ... up to frame `last` only.
  AgreesWithTruthFrom Until(int last) const {
    AgreesWithTruthFrom a = *this;
    a.last_ = last;
    return a;
  }

  template <typename Trace>
  bool MatchAndExplain(const Trace& trace, ::testing::MatchResultListener* listener) const {
    int checked = 0;
    for (const harness::FrameRecord& f : internal::FramesOf(trace)) {
      if (f.frame < frame_ || f.frame > last_) continue;
      ++checked;
      if (!f.missing.empty() || !f.unexpected.empty()) {
        *listener << "frame " << f.frame << " (step " << f.step << ") misses "
                  << internal::Listed(f.missing) << " and believes untrue "
                  << internal::Listed(f.unexpected);
        return false;
      }
    }
    if (checked == 0) *listener << "the trace has no frame in " << Frames();
    return checked > 0;
  }
  void DescribeTo(std::ostream* os) const { *os << "agrees with the truth in " << Frames(); }
  void DescribeNegationTo(std::ostream* os) const {
    *os << "disagrees with the truth in some frame of " << Frames();
  }
  template <typename Trace>
  operator ::testing::Matcher<Trace>() const {  // NOLINT: a matcher converts implicitly
    return ::testing::MakePolymorphicMatcher(*this);
  }

 private:
  std::string Frames() const {
    return last_ == INT_MAX ? "every frame from " + std::to_string(frame_) + " on"
                            : "frames " + std::to_string(frame_) + "-" + std::to_string(last_);
  }
  int frame_;
  int last_ = INT_MAX;
};

}  // namespace scenecheck::testing
