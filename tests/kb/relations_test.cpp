// Tests of kb/src/relations.cpp and kb/src/geometry.cpp: footprint geometry and RCC8,
// eq. 6 (on), 8 (stability), 9 (near), the unary predicates, facts and PDDL.

#include "scenecheck/kb/relations.h"

#include <cctype>
#include <cmath>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "scenecheck/kb/geometry.h"

namespace scenecheck::kb {
namespace {

constexpr double kTol = 1e-12;
constexpr double kDeg = M_PI / 180.0;

OrientedBox Box(double x, double y, double z, double size = 0.06, double yaw_rad = 0.0) {
  OrientedBox b;
  b.center_W = Eigen::Vector3d(x, y, z);
  b.size_m = Eigen::Vector3d::Constant(size);
  b.yaw_rad = yaw_rad;
  return b;
}

OrientedBox Box(const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw_rad = 0.0) {
  OrientedBox b;
  b.center_W = c;
  b.size_m = size;
  b.yaw_rad = yaw_rad;
  return b;
}

ObjectBelief Object(int id, const OrientedBox& box, bool held = false) {
  ObjectBelief o;
  o.id = id;
  o.box_W = box;
  o.confidence = 1.0;
  o.held = held;
  return o;
}

SupportPlane Plane(double height_m) {
  SupportPlane p;
  p.normal_W = Eigen::Vector3d::UnitZ();
  p.d = -height_m;
  return p;
}

std::string Letter(int id) { return std::string(1, static_cast<char>('a' + id - 1)); }

// --- geometry ------------------------------------------------------------------------------

TEST(Geometry, IntersectionOfOffsetSquares) {
  const ConvexPolygon overlap =
      IntersectConvex(Footprint(Box(0.0, 0.0, 0.0)), Footprint(Box(0.015, 0.0, 0.0)));
  EXPECT_NEAR(Area(overlap), 0.045 * 0.06, kTol);
  EXPECT_NEAR(MinWidth(overlap), 0.045, kTol);
}

TEST(Geometry, IntersectionOfRotatedSquaresIsARegularOctagon) {
  // Two squares with inradius r = 3 cm, one turned by 45 deg: a regular octagon of inradius
  // r, area 8 r^2 tan(22.5 deg), width 2 r.
  const ConvexPolygon overlap = IntersectConvex(Footprint(Box(0.0, 0.0, 0.0)),
                                                Footprint(Box(0.0, 0.0, 0.0, 0.06, 45 * kDeg)));
  EXPECT_EQ(overlap.size, 8);
  EXPECT_NEAR(Area(overlap), 8 * 0.03 * 0.03 * std::tan(22.5 * kDeg), 1e-12);
  EXPECT_NEAR(MinWidth(overlap), 0.06, 1e-12);
}

TEST(Geometry, DistanceBetweenDisjointFootprints) {
  EXPECT_NEAR(Distance(Footprint(Box(0, 0, 0)), Footprint(Box(0.1, 0, 0))), 0.04, kTol);
  // Corner to corner along the diagonal: (0.04, 0.04) apart.
  EXPECT_NEAR(Distance(Footprint(Box(0, 0, 0)), Footprint(Box(0.1, 0.1, 0))), std::sqrt(2.0) * 0.04,
              kTol);
  EXPECT_DOUBLE_EQ(Distance(Footprint(Box(0, 0, 0)), Footprint(Box(0.03, 0, 0))), 0.0);
}

TEST(Geometry, Iou3dOfBoxes) {
  EXPECT_NEAR(Iou3d(Box(0, 0, 0), Box(0, 0, 0)), 1.0, kTol);
  EXPECT_NEAR(Iou3d(Box(0, 0, 0), Box(0.03, 0, 0)), 1.0 / 3.0, kTol);  // half overlaps
  EXPECT_NEAR(Iou3d(Box(0, 0, 0), Box(0.03, 0, 0.03)), 0.25 / 1.75, kTol);
  EXPECT_DOUBLE_EQ(Iou3d(Box(0, 0, 0), Box(0.1, 0, 0)), 0.0);
  EXPECT_DOUBLE_EQ(Iou3d(Box(0, 0, 0, 0.0), Box(0, 0, 0, 0.0)), 0.0);  // empty boxes
}

TEST(Geometry, WorldAlignedExtentOfYawedBox) {
  const Eigen::Vector3d size(0.1, 0.02, 0.03);
  EXPECT_TRUE(WorldAlignedExtent(Box({0, 0, 0}, size, 90 * kDeg))
                  .isApprox(Eigen::Vector3d(0.02, 0.1, 0.03), 1e-12));
  const double d = (0.1 + 0.02) / std::sqrt(2.0);
  EXPECT_TRUE(WorldAlignedExtent(Box({0, 0, 0}, size, 45 * kDeg))
                  .isApprox(Eigen::Vector3d(d, d, 0.03), 1e-12));
}

// --- RCC8 of footprints ------------------------------------------------------------------

constexpr double kRes = 1e-6;

TEST(FootprintRcc8, DisconnectedApart) {
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.1, 0, 0), kRes), Rcc8::kDC);
}

TEST(FootprintRcc8, ExternallyConnectedWhenEdgesTouch) {
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.06, 0, 0), kRes), Rcc8::kEC);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.06, 0.02, 0.5), kRes),
            Rcc8::kEC);  // heights do not matter
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.06, 0.06, 0), kRes), Rcc8::kEC);  // corners
}

TEST(FootprintRcc8, PartialOverlap) {
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.03, 0.01, 0), kRes), Rcc8::kPO);
}

TEST(FootprintRcc8, ContainmentAndEquality) {
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0, 0, 0), kRes), Rcc8::kEQ);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0, 0.02), Box(0, 0, 0), kRes), Rcc8::kNTPP);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0, 0, 0, 0.02), kRes), Rcc8::kNTPPi);
  // A 2 cm square against the inside of the 6 cm square's edge.
  EXPECT_EQ(FootprintRcc8(Box(0.02, 0, 0, 0.02), Box(0, 0, 0), kRes), Rcc8::kTPP);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.02, 0, 0, 0.02), kRes), Rcc8::kTPPi);
}

TEST(FootprintRcc8, RotatedFootprints) {
  const double half_diagonal = 0.03 * std::sqrt(2.0);
  // A diamond (square turned 45 deg) off the square's corner: their world-aligned extents
  // overlap, the footprints do not.
  const OrientedBox diamond_off_corner = Box(0.06, 0.06, 0, 0.06, 45 * kDeg);
  ASSERT_LT(0.06 - 0.5 * WorldAlignedExtent(diamond_off_corner).x(), 0.03);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), diamond_off_corner, kRes), Rcc8::kDC);
  // The diamond's vertex on the square's edge.
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.03 + half_diagonal, 0, 0, 0.06, 45 * kDeg), kRes),
            Rcc8::kEC);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.06, 0, 0, 0.06, 45 * kDeg), kRes), Rcc8::kPO);
  // A 2 cm diamond inside, and a 6 cm square turned 30 deg inside a 10 cm one.
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0, 0.02, 45 * kDeg), Box(0, 0, 0), kRes), Rcc8::kNTPP);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0, 0.06, 30 * kDeg), Box(0, 0, 0, 0.10), kRes), Rcc8::kNTPP);
}

TEST(FootprintRcc8, ToleranceDecidesWhatCountsAsTouching) {
  // Interiors overlap 3 mm deep: PO at fine resolution, EC at 5 mm.
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.057, 0, 0), kRes), Rcc8::kPO);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.057, 0, 0), 0.005), Rcc8::kEC);
  // 3 mm apart: DC at fine resolution, EC at 5 mm.
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.063, 0, 0), kRes), Rcc8::kDC);
  EXPECT_EQ(FootprintRcc8(Box(0, 0, 0), Box(0.063, 0, 0), 0.005), Rcc8::kEC);
}

// --- eq. 6 and 8 ---------------------------------------------------------------------------

TEST(OnRelation, CubeOffsetAQuarterOfItsSizeHasStabilityOneHalf) {
  RelationParams params;
  params.stable_min_stability = 0.5;
  // 6 cm cubes, the top shifted 1.5 cm in x: (3 - 1.5) / 3 = 0.5 in x, 1 in y.
  const Relations r =
      ComputeRelations({Object(1, Box(0, 0, 0.03)), Object(2, Box(0.015, 0, 0.09))}, {}, params);
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_EQ(r.on[0].top, 2);
  EXPECT_EQ(r.on[0].bottom, 1);
  EXPECT_NEAR(r.on[0].stability, 0.5, kTol);
  EXPECT_TRUE(r.on[0].stable);  // stable_min_stability 0.5
}

TEST(OnRelation, DefaultThresholdCallsStableWhatPhysicsKeeps) {
  // A 2 cm offset keeps the centre of mass 1 cm inside the support: physically stable,
  // stability 1/3; 2.8 cm leaves 2 mm: stability 1/15, below the default 0.1.
  const RelationParams params;
  Relations r =
      ComputeRelations({Object(1, Box(0, 0, 0.03)), Object(2, Box(0.02, 0, 0.09))}, {}, params);
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_NEAR(r.on[0].stability, 1.0 / 3.0, kTol);
  EXPECT_TRUE(r.on[0].stable);
  r = ComputeRelations({Object(1, Box(0, 0, 0.03)), Object(2, Box(0.028, 0, 0.09))}, {}, params);
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_NEAR(r.on[0].stability, 1.0 / 15.0, kTol);
  EXPECT_FALSE(r.on[0].stable);
}

TEST(OnRelation, StabilityIsTheProductOverBothAxes) {
  EXPECT_NEAR(OnStability(Box(0.015, 0.015, 0.09), Box(0, 0, 0.03)), 0.25, kTol);
  // 1 cm in x, 2 cm in y: (1 - 1/3) (1 - 2/3) = 2/9.
  EXPECT_NEAR(OnStability(Box(0.01, -0.02, 0.09), Box(0, 0, 0.03)), 2.0 / 9.0, kTol);
  EXPECT_NEAR(OnStability(Box(0, 0, 0.09), Box(0, 0, 0.03)), 1.0, kTol);
  RelationParams strict;
  strict.stable_min_stability = 0.5;
  const Relations r = ComputeRelations(
      {Object(1, Box(0, 0, 0.03)), Object(2, Box(0.015, 0.015, 0.09))}, {}, strict);
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_NEAR(r.on[0].stability, 0.25, kTol);
  EXPECT_FALSE(r.on[0].stable);
}

TEST(OnRelation, StabilityIsMeasuredInTheTopObjectsFrame) {
  // A 10 x 6 cm top turned 90 deg: its own y axis is world -x, its y size 6 cm. Shifted
  // 1.5 cm in world x over a 6 cm cube it overhangs 1.5 cm along its y: 0.5. Along its
  // own x (10 cm, world y) it overhangs 2 cm on each side: (5 - 2) / 5 = 0.6.
  const OrientedBox top = Box({0.015, 0, 0.09}, {0.10, 0.06, 0.06}, 90 * kDeg);
  EXPECT_NEAR(OnStability(top, Box(0, 0, 0.03)), 0.5 * 0.6, 1e-12);
  // A smaller top anywhere inside the bottom is fully supported, turned or not.
  EXPECT_NEAR(OnStability(Box(0.02, 0.02, 0.09, 0.04), Box(0, 0, 0.03, 0.10)), 1.0, kTol);
  EXPECT_NEAR(OnStability(Box(0, 0, 0.09, 0.06, 45 * kDeg), Box(0, 0, 0.03, 0.10)), 1.0, 1e-12);
}

TEST(OnRelation, CentreBeyondTheEdgeHasStabilityZero) {
  // Overlap 1 cm deep (enough for on), the top's centre 2 cm past the bottom's edge.
  const Relations r = ComputeRelations({Object(1, Box(0, 0, 0.03)), Object(2, Box(0.05, 0, 0.09))},
                                       {}, RelationParams{});
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_DOUBLE_EQ(r.on[0].stability, 0.0);
  EXPECT_FALSE(r.on[0].stable);
}

TEST(OnRelation, NeedsTheGapWithinTheThreshold) {
  const RelationParams params;
  // Bottom of the top 1 cm above the lower cube's top: still on (noisy boxes).
  EXPECT_TRUE(OnGap(Box(0, 0, 0.10), Box(0, 0, 0.03), params).has_value());
  EXPECT_NEAR(*OnGap(Box(0, 0, 0.10), Box(0, 0, 0.03), params), 0.01, kTol);
  // 3 cm above: not on.
  EXPECT_FALSE(OnGap(Box(0, 0, 0.12), Box(0, 0, 0.03), params).has_value());
  // Never the lower one on the higher one.
  EXPECT_FALSE(OnGap(Box(0, 0, 0.03), Box(0, 0, 0.09), params).has_value());
}

TEST(OnRelation, NeedsFootprintsToOverlapNotJustTouch) {
  const RelationParams params;
  EXPECT_FALSE(OnGap(Box(0.06, 0, 0.09), Box(0, 0, 0.03), params).has_value());   // EC
  EXPECT_FALSE(OnGap(Box(0.057, 0, 0.09), Box(0, 0, 0.03), params).has_value());  // 3 mm
  EXPECT_TRUE(OnGap(Box(0.05, 0, 0.09), Box(0, 0, 0.03), params).has_value());    // 1 cm
  EXPECT_FALSE(OnGap(Box(0.1, 0, 0.09), Box(0, 0, 0.03), params).has_value());    // DC
}

// A 20 cm plank (id 3, bottom at 7 cm, centred at x = plank_x) over a 6 cm cube (id 1,
// at x = cube_x: gap 1 cm) and a 7 cm tall box (id 2, at x = 0.07: gap 0).
std::vector<ObjectBelief> PlankOverCubeAndTallBox(double plank_x, double cube_x) {
  return {Object(1, Box(cube_x, 0, 0.03)), Object(2, Box({0.07, 0, 0.035}, {0.06, 0.06, 0.07})),
          Object(3, Box({plank_x, 0, 0.08}, {0.20, 0.06, 0.02}))};
}

TEST(OnRelation, PicksTheSupportWithTheSmallestGap) {
  // The plank's centre (x = 0.05) over the tall box's contact (x in [0.04, 0.10]): it
  // stands on the tall box alone, and a flat bottom on it does not touch the cube.
  const Relations r = ComputeRelations(PlankOverCubeAndTallBox(0.05, -0.02), {}, RelationParams{});
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_EQ(r.on[0].top, 3);
  EXPECT_EQ(r.on[0].bottom, 2);
  EXPECT_TRUE(r.on[0].stable);
}

TEST(OnRelation, WhatTheHighestSupportCannotHoldRestsOnTheLowerOneToo) {
  // The plank centred between the two (x = 0): on the tall box alone its centre would lie
  // 4 cm past the contact and it would tip; a still plank rests on the cube 1 cm lower too
  // (box tops a centimetre apart within on_max_gap_m are one contact), and stands on both.
  const std::vector<ObjectBelief> objects = PlankOverCubeAndTallBox(0.0, -0.07);
  const Relations r = ComputeRelations(objects, {}, RelationParams{});
  ASSERT_EQ(r.on.size(), 2u);
  EXPECT_EQ(r.on[0].bottom, 1);
  EXPECT_EQ(r.on[1].bottom, 2);
  for (const OnRelation& on : r.on) {
    EXPECT_EQ(on.top, 3);
    EXPECT_TRUE(on.stable);
  }
  // Beyond on_max_gap_m the cube is no contact: on the tall box alone, unstable.
  RelationParams tight;
  tight.on_max_gap_m = 0.005;
  const Relations apart = ComputeRelations(objects, {}, tight);
  ASSERT_EQ(apart.on.size(), 1u);
  EXPECT_EQ(apart.on[0].bottom, 2);
  EXPECT_FALSE(apart.on[0].stable);
}

TEST(OnRelation, ABridgeRestsOnBothSupports) {
  // A 16 x 6 x 4 cm board across two 6 cm cubes whose centres are 10 cm apart: its
  // centre is 2 cm short of either contact, so eq. 8 of either pair alone is 0; the hull
  // of both contacts spans the board's whole length: 1.
  const Relations r = ComputeRelations({Object(1, Box(-0.05, 0, 0.03)), Object(2, Box(0.05, 0, 0.03)),
                                        Object(3, Box({0, 0, 0.08}, {0.16, 0.06, 0.04}))},
                                       {}, RelationParams{});
  ASSERT_EQ(r.on.size(), 2u);
  for (const OnRelation& on : r.on) {
    EXPECT_EQ(on.top, 3);
    EXPECT_NEAR(on.stability, 1.0, 1e-9);
    EXPECT_DOUBLE_EQ(on.pairwise_stability, 0.0);
    EXPECT_TRUE(on.stable);
  }
  EXPECT_EQ(r.on[0].bottom, 1);
  EXPECT_EQ(r.on[1].bottom, 2);
  EXPECT_EQ(r.clear, std::vector<int>({3}));
  // 1 and 2 are 10 cm apart (at most 12: near); 3 is on both.
  EXPECT_EQ(r.near, (std::vector<std::pair<int, int>>{{1, 2}}));
  EXPECT_EQ(ToFacts(r, Letter),
            std::vector<std::string>({"clear(c)", "handempty", "near(a,b)", "on(c,a)", "on(c,b)",
                                      "on_ground(a)", "on_ground(b)", "stable(c,a)",
                                      "stable(c,b)"}));
}

TEST(OnRelation, ABridgeWithItsCentreOutsideBothSupportsIsUnstable) {
  // Two 6 cm cubes side by side (contacts over x in [-0.06, 0.06]) under a 30 cm plank
  // centred at x = 0.08: over both, its centre 2 cm past the hull of the contacts. Centred
  // at x = 0.05 it is 1 cm inside: (0.01 / 0.15) along x.
  auto plank_on_two = [](double x) {
    return ComputeRelations({Object(1, Box(-0.03, 0, 0.03)), Object(2, Box(0.03, 0, 0.03)),
                             Object(3, Box({x, 0, 0.07}, {0.30, 0.06, 0.02}))},
                            {}, RelationParams{});
  };
  Relations r = plank_on_two(0.08);
  ASSERT_EQ(r.on.size(), 2u);
  for (const OnRelation& on : r.on) {
    EXPECT_DOUBLE_EQ(on.stability, 0.0);
    EXPECT_FALSE(on.stable);
  }
  r = plank_on_two(0.05);
  ASSERT_EQ(r.on.size(), 2u);
  EXPECT_NEAR(r.on[0].stability, 0.01 / 0.15, 1e-9);
}

TEST(OnRelation, WhatAnObjectCarriesMovesItsCentreOfPressure) {
  // 6 cm cubes. B 2.8 cm off A alone: stability 1/15, unstable. With C on it 1.8 cm back
  // towards A, B and C weigh at x = 0.019, 1.1 cm inside A's edge: (0.011 / 0.03).
  const OrientedBox a = Box(0, 0, 0.03);
  const OrientedBox b = Box(0.028, 0, 0.09);
  const OrientedBox c = Box(0.010, 0, 0.15);
  const RelationParams params;
  Relations r = ComputeRelations({Object(1, a), Object(2, b)}, {}, params);
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_FALSE(r.on[0].stable);
  r = ComputeRelations({Object(1, a), Object(2, b), Object(3, c)}, {}, params);
  ASSERT_EQ(r.on.size(), 2u);
  EXPECT_EQ(r.on[0].top, 2);
  EXPECT_NEAR(r.on[0].stability, 0.011 / 0.03, 1e-9);
  EXPECT_NEAR(r.on[0].pairwise_stability, 1.0 / 15.0, 1e-9);
  EXPECT_TRUE(r.on[0].stable);
  EXPECT_EQ(r.on[1].top, 3);
  EXPECT_NEAR(r.on[1].stability, 0.012 / 0.03, 1e-9);  // C over B, nothing above it
  EXPECT_TRUE(r.on[1].stable);
  // The other way: B 2 cm off (stable alone), C 2.5 cm further out: together at
  // x = 0.0325, past A's edge.
  r = ComputeRelations({Object(1, a), Object(2, Box(0.02, 0, 0.09)), Object(3, Box(0.045, 0, 0.15))},
                       {}, params);
  ASSERT_EQ(r.on.size(), 2u);
  EXPECT_NEAR(r.on[0].pairwise_stability, 1.0 / 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.on[0].stability, 0.0);
  EXPECT_FALSE(r.on[0].stable);
}

TEST(OnRelation, ALowerSupportWithinTheTieToleranceCountsToo) {
  // The plank of PicksTheSupportWithTheSmallestGap (standing on the tall box alone) over a
  // cube whose top is 5 mm below the tall box's (within on_support_tie_m = 8 mm): on both.
  const OrientedBox plank = Box({0.05, 0, 0.08}, {0.20, 0.06, 0.02});
  const OrientedBox lower = Box({-0.02, 0, 0.0325}, {0.06, 0.06, 0.065});
  const OrientedBox tall = Box({0.07, 0, 0.035}, {0.06, 0.06, 0.07});
  RelationParams params;
  EXPECT_EQ(ComputeRelations({Object(1, lower), Object(2, tall), Object(3, plank)}, {}, params)
                .on.size(),
            2u);
  params.on_support_tie_m = 0.004;
  EXPECT_EQ(ComputeRelations({Object(1, lower), Object(2, tall), Object(3, plank)}, {}, params)
                .on.size(),
            1u);
}

// --- unary predicates ----------------------------------------------------------------------

TEST(SupportRelations, OnTableOnGroundAndClear) {
  const std::vector<SupportPlane> planes = {Plane(0.72), Plane(0.0)};
  const std::vector<ObjectBelief> objects = {
      Object(1, Box(1.2, 0.0, 0.75)),   // on the table
      Object(2, Box(0.5, 0.5, 0.03)),   // on the ground
      Object(3, Box(1.2, 0.0, 0.81)),   // on 1
      Object(4, Box(1.2, -0.3, 0.80)),  // 5 cm above the table: on nothing
  };
  const Relations r = ComputeRelations(objects, planes, RelationParams{});
  ASSERT_EQ(r.on.size(), 1u);
  EXPECT_EQ(r.on[0].top, 3);
  EXPECT_EQ(r.on_table, std::vector<int>({1}));
  EXPECT_EQ(r.on_ground, std::vector<int>({2}));
  EXPECT_EQ(r.clear, std::vector<int>({2, 3, 4}));
  EXPECT_TRUE(r.held.empty());
}

TEST(SupportRelations, GroundAssumedWhenNotSegmented) {
  const std::vector<ObjectBelief> objects = {Object(1, Box(0.5, 0.0, 0.03))};
  EXPECT_EQ(ComputeRelations(objects, {}, RelationParams{}).on_ground, std::vector<int>({1}));
  RelationParams only_seen;
  only_seen.assume_ground_plane = false;
  const Relations r = ComputeRelations(objects, {}, only_seen);
  EXPECT_TRUE(r.on_ground.empty());
  EXPECT_TRUE(r.on_table.empty());
}

TEST(SupportRelations, HeldObjectIsOnlyHolding) {
  const std::vector<ObjectBelief> objects = {
      Object(1, Box(0.5, 0.0, 0.03)),
      Object(2, Box(0.5, 0.0, 0.09), /*held=*/true),  // lifted off 1, just above it
  };
  const Relations r = ComputeRelations(objects, {}, RelationParams{});
  EXPECT_TRUE(r.on.empty());
  EXPECT_TRUE(r.near.empty());
  EXPECT_EQ(r.held, std::vector<int>({2}));
  EXPECT_EQ(r.clear, std::vector<int>({1}));
  EXPECT_EQ(r.on_ground, std::vector<int>({1}));
  const std::vector<std::string> facts = ToFacts(r, Letter);
  EXPECT_EQ(facts, std::vector<std::string>({"clear(a)", "holding(b)", "on_ground(a)"}));
}

// --- eq. 9 -------------------------------------------------------------------------------

TEST(NearRelation, CentresWithinTheSumOfTheSizesOnEachAxis) {
  // 6 cm cubes: near while the centres are at most 12 cm apart on every axis.
  auto near = [](const OrientedBox& a, const OrientedBox& b) {
    return !ComputeRelations({Object(1, a), Object(2, b)}, {}, RelationParams{}).near.empty();
  };
  EXPECT_TRUE(near(Box(0, 0, 0.03), Box(0.11, 0, 0.03)));
  EXPECT_TRUE(near(Box(0, 0, 0.03), Box(0.12, 0.12, 0.03)));
  EXPECT_FALSE(near(Box(0, 0, 0.03), Box(0.13, 0, 0.03)));
  EXPECT_FALSE(near(Box(0, 0, 0.03), Box(0.05, 0.125, 0.03)));
  EXPECT_FALSE(near(Box(0, 0, 0.03), Box(0.05, 0, 0.16)));  // 13 cm above
}

TEST(NearRelation, UsesWorldAlignedExtentsOfYawedBoxes) {
  // A 10 x 2 x 2 cm stick and a 2 cm cube 10 cm away along x.
  auto near = [](double stick_yaw_rad) {
    const OrientedBox stick = Box({0, 0, 0.01}, {0.10, 0.02, 0.02}, stick_yaw_rad);
    return !ComputeRelations({Object(1, stick), Object(2, Box(0.10, 0, 0.01, 0.02))}, {},
                             RelationParams{})
                .near.empty();
  };
  EXPECT_TRUE(near(0.0));         // 0.10 + 0.02 >= 0.10
  EXPECT_FALSE(near(90 * kDeg));  // 0.02 + 0.02 < 0.10
}

TEST(NearRelation, EachPairOnceLowerIdFirst) {
  const Relations r = ComputeRelations(
      {Object(5, Box(0, 0, 0.03)), Object(2, Box(0.08, 0, 0.03)), Object(9, Box(2, 2, 0.03))}, {},
      RelationParams{});
  ASSERT_EQ(r.near.size(), 1u);
  EXPECT_EQ(r.near[0], std::make_pair(2, 5));
}

TEST(NearRelation, ExclusiveWithOn) {
  const Relations stacked = ComputeRelations(
      {Object(1, Box(0, 0, 0.03)), Object(2, Box(0.01, 0, 0.09))}, {}, RelationParams{});
  EXPECT_EQ(stacked.on.size(), 1u);
  EXPECT_TRUE(stacked.near.empty());
  // Lifted 3 cm off (no longer on), the same pair is near.
  const Relations apart = ComputeRelations(
      {Object(1, Box(0, 0, 0.03)), Object(2, Box(0.01, 0, 0.12))}, {}, RelationParams{});
  EXPECT_TRUE(apart.on.empty());
  EXPECT_EQ(apart.near.size(), 1u);
}

// --- facts and PDDL ------------------------------------------------------------------------

// a on the table, b on a (stable), c on the table near a, d held.
std::vector<ObjectBelief> SmallScene() {
  return {
      Object(1, Box(1.2, 0.0, 0.75)),
      Object(2, Box(1.21, 0.0, 0.81)),
      Object(3, Box(1.2, 0.1, 0.75)),
      Object(4, Box(0.6, 0.0, 1.0), /*held=*/true),
  };
}

TEST(Facts, SortedStringsOfEveryPredicate) {
  const Relations r = ComputeRelations(SmallScene(), {Plane(0.72), Plane(0.0)}, RelationParams{});
  const std::vector<std::string> expected = {
      "clear(b)", "clear(c)",    "holding(d)",  "near(a,c)",   "near(b,c)",
      "on(b,a)",  "on_table(a)", "on_table(c)", "stable(b,a)",
  };
  EXPECT_EQ(ToFacts(r, Letter), expected);
}

TEST(Facts, HandemptyAndNearNamesSortedWithinThePair) {
  Relations r;
  r.near = {{1, 2}};
  r.clear = {1, 2};
  // Names in the opposite order of the ids.
  auto name = [](int id) { return id == 1 ? std::string("zeta") : std::string("alpha"); };
  EXPECT_EQ(ToFacts(r, name), std::vector<std::string>({"clear(alpha)", "clear(zeta)", "handempty",
                                                        "near(alpha,zeta)"}));
}

// A minimal s-expression reader: enough to check that the PDDL is balanced and to read it.
struct Sexp {
  std::string atom;
  std::vector<Sexp> list;
  bool is_list = false;
  std::string ToString() const {
    if (!is_list) return atom;
    std::string s = "(";
    for (std::size_t i = 0; i < list.size(); ++i) s += (i ? " " : "") + list[i].ToString();
    return s + ")";
  }
};

Sexp ParseSexp(const std::string& text, std::size_t& pos) {
  while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  if (pos >= text.size()) throw std::runtime_error("s-expression: unexpected end");
  Sexp e;
  if (text[pos] == ')') throw std::runtime_error("s-expression: unexpected ')'");
  if (text[pos] == '(') {
    e.is_list = true;
    ++pos;
    for (;;) {
      while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
      if (pos >= text.size()) throw std::runtime_error("s-expression: unbalanced '('");
      if (text[pos] == ')') {
        ++pos;
        return e;
      }
      e.list.push_back(ParseSexp(text, pos));
    }
  }
  while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos])) &&
         text[pos] != '(' && text[pos] != ')') {
    e.atom += text[pos++];
  }
  return e;
}

// The one top-level expression of text; throws when unbalanced or followed by more.
Sexp ParseWhole(const std::string& text) {
  std::size_t pos = 0;
  Sexp e = ParseSexp(text, pos);
  while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  if (pos != text.size()) throw std::runtime_error("s-expression: text after the expression");
  return e;
}

const Sexp* Section(const Sexp& problem, const std::string& key) {
  for (const Sexp& s : problem.list) {
    if (s.is_list && !s.list.empty() && s.list[0].atom == key) return &s;
  }
  return nullptr;
}

TEST(SexpReader, RejectsUnbalancedText) {
  EXPECT_THROW(ParseWhole("(a (b)"), std::runtime_error);
  EXPECT_THROW(ParseWhole("(a))"), std::runtime_error);
  EXPECT_EQ(ParseWhole(" (a (b c)) ").ToString(), "(a (b c))");
}

TEST(Pddl, BlocksProblemWithTheInitAtoms) {
  const Relations r = ComputeRelations(SmallScene(), {Plane(0.72), Plane(0.0)}, RelationParams{});
  const std::string pddl = ToPddl(r, {1, 2, 3, 4}, Letter, "scene-1");
  const Sexp problem = ParseWhole(pddl);
  ASSERT_TRUE(problem.is_list);
  ASSERT_GE(problem.list.size(), 6u);
  EXPECT_EQ(problem.list[0].atom, "define");
  EXPECT_EQ(problem.list[1].ToString(), "(problem scene-1)");
  ASSERT_NE(Section(problem, ":domain"), nullptr);
  EXPECT_EQ(Section(problem, ":domain")->ToString(), "(:domain BLOCKS)");
  ASSERT_NE(Section(problem, ":objects"), nullptr);
  EXPECT_EQ(Section(problem, ":objects")->ToString(), "(:objects a b c d)");
  ASSERT_NE(Section(problem, ":goal"), nullptr);
  EXPECT_EQ(Section(problem, ":goal")->ToString(), "(:goal (and))");
  const Sexp* init = Section(problem, ":init");
  ASSERT_NE(init, nullptr);
  std::set<std::string> atoms;
  for (std::size_t i = 1; i < init->list.size(); ++i) atoms.insert(init->list[i].ToString());
  // No near or stable: the BLOCKS domain has neither. d is held: no handempty.
  EXPECT_EQ(atoms, std::set<std::string>({"(on b a)", "(ontable a)", "(ontable c)", "(clear b)",
                                          "(clear c)", "(holding d)"}));
}

TEST(Pddl, OnGroundIsOntableAndEmptyHandIsHandempty) {
  Relations r;
  r.on_ground = {1};
  r.on_table = {2};
  r.clear = {1, 2};
  const Sexp problem = ParseWhole(ToPddl(r, {1, 2}, Letter, "p"));
  const Sexp* init = Section(problem, ":init");
  ASSERT_NE(init, nullptr);
  std::set<std::string> atoms;
  for (std::size_t i = 1; i < init->list.size(); ++i) atoms.insert(init->list[i].ToString());
  EXPECT_EQ(atoms, std::set<std::string>(
                       {"(ontable a)", "(ontable b)", "(clear a)", "(clear b)", "(handempty)"}));
}

TEST(Pddl, RejectsNamesPddlCannotRead) {
  Relations r;
  r.clear = {1};
  auto spaced = [](int) { return std::string("kb 1"); };
  EXPECT_THROW(ToPddl(r, {1}, spaced, "p"), std::invalid_argument);
  EXPECT_THROW(ToPddl(r, {1}, Letter, "bad name"), std::invalid_argument);
  EXPECT_THROW(ToPddl(r, {2}, Letter, "p"), std::invalid_argument);  // 1 is not listed
}

TEST(RelationValidation, RejectsBadInput) {
  RelationParams p;
  p.on_max_gap_m = -0.01;
  EXPECT_THROW(ComputeRelations({}, {}, p), std::invalid_argument);
  EXPECT_THROW(
      ComputeRelations({Object(1, Box(0, 0, 0)), Object(1, Box(1, 0, 0))}, {}, RelationParams{}),
      std::invalid_argument);
  SupportPlane down = Plane(0.0);
  down.normal_W = -Eigen::Vector3d::UnitZ();
  EXPECT_THROW(ComputeRelations({}, {down}, RelationParams{}), std::invalid_argument);
  EXPECT_TRUE(ComputeRelations({}, {}, RelationParams{}).on.empty());  // nothing: empty
}

}  // namespace
}  // namespace scenecheck::kb
