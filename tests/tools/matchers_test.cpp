// The scenario matchers (scenecheck/testing/matchers.h) on traces written out by hand:
// each matches what it says, fails otherwise, and its failure names the frame.

#include "scenecheck/testing/matchers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace scenecheck::testing {
namespace {

using ::testing::DescribeMatcher;
using ::testing::ExplainMatchResult;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StringMatchResultListener;

harness::FrameRecord Frame(int frame, int step, std::vector<std::string> believed,
                           std::vector<std::string> missing = {},
                           std::vector<std::string> unexpected = {}) {
  harness::FrameRecord f;
  f.frame = frame;
  f.step = step;
  f.believed = std::move(believed);
  f.missing = std::move(missing);
  f.unexpected = std::move(unexpected);
  return f;
}

/// Frames 0-1 of step 1, 2-3 of step 2, 4 of step 3: on(a,b) is believed from frame 2,
/// but lost again in frame 4; frame 1 misses on_table(c).
harness::RunResult Trace() {
  harness::RunResult r;
  r.frames = {Frame(0, 1, {"on_table(a)", "on_table(b)"}),
              Frame(1, 1, {"on_table(a)", "on_table(b)"}, {"on_table(c)"}),
              Frame(2, 2, {"on(a,b)", "on_table(b)"}),
              Frame(3, 2, {"on(a,b)", "on_table(b)"}),
              Frame(4, 3, {"on_table(b)"}, {}, {"clear(b)"})};
  return r;
}

template <typename M>
std::string Why(const M& matcher, const harness::RunResult& trace) {
  StringMatchResultListener listener;
  ExplainMatchResult(::testing::Matcher<const harness::RunResult&>(matcher), trace, &listener);
  return listener.str();
}

TEST(MatchersTest, BelievesReadsTheLastFrameOrTheLastFrameOfAStep) {
  const harness::RunResult trace = Trace();
  EXPECT_THAT(trace, Believes("on_table(b)"));
  EXPECT_THAT(trace, Not(Believes("on(a,b)")));
  EXPECT_THAT(trace, Believes("on(a,b)").AfterStep(2));
  EXPECT_THAT(trace, Not(Believes("on(a,b)").AfterStep(1)));
  EXPECT_THAT(trace, Believes("on_table(a)").DuringStep(1));
  EXPECT_THAT(trace, Not(Believes("on(a,b)").AfterStep(7)));  // no such step: no frame
  EXPECT_THAT(Why(Believes("on(a,b)"), trace),
              HasSubstr("not in frame 4 (step 3), which believes on_table(b)"));
  EXPECT_EQ(DescribeMatcher<const harness::RunResult&>(Believes("on(a,b)").AfterStep(2)),
            "believes on(a,b) in the last frame of step 2");
}

TEST(MatchersTest, HoldsThroughoutNeedsEveryFrameOfItsSteps) {
  const harness::RunResult trace = Trace();
  EXPECT_THAT(trace, HoldsThroughout("on_table(b)"));
  EXPECT_THAT(trace, Not(HoldsThroughout("on(a,b)").FromStep(2)));
  EXPECT_THAT(trace, HoldsThroughout("on(a,b)").Steps(2, 2));
  EXPECT_THAT(Why(HoldsThroughout("on_table(a)"), trace), HasSubstr("not in frame 2 (step 2)"));
  // The frames so far (Session::frames()) are a trace too.
  EXPECT_THAT(trace.frames, HoldsThroughout("on_table(b)"));
}

TEST(MatchersTest, AgreesWithTruthFromNamesTheFirstFrameThatDisagrees) {
  const harness::RunResult trace = Trace();
  EXPECT_THAT(trace, AgreesWithTruthFrom(2).Until(3));
  EXPECT_THAT(trace, Not(AgreesWithTruthFrom(0)));
  EXPECT_THAT(Why(AgreesWithTruthFrom(0), trace),
              HasSubstr("frame 1 (step 1) misses on_table(c) and believes untrue nothing"));
  EXPECT_THAT(Why(AgreesWithTruthFrom(2), trace),
              HasSubstr("frame 4 (step 3) misses nothing and believes untrue clear(b)"));
  EXPECT_THAT(trace, Not(AgreesWithTruthFrom(5)));  // no frame from 5 on
}

}  // namespace
}  // namespace scenecheck::testing
