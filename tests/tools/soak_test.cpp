// Soak (CTest label `soak`, outside the default set): a long scenario that uses every
// step kind, run in one process, must keep its memory. The scene cycles through every
// step, putting its objects back at the start of each cycle, for 10 000 frames; the
// resident set is read from /proc/self/statm after every frame.

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "project_catalog.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/scene.h"

namespace {

namespace harness = scenecheck::harness;
namespace sim = scenecheck::sim;

constexpr int kFrames = 10000;
// Half the run: what a run holds once warm can still step up when a frame first needs a
// larger buffer (one run held 154 MB at frame 2000 and 158 MB from frame 3000 on, flat
// to the end); a leak grows through the second half.
constexpr int kWarmUpFrames = 5000;

/// Resident set size in bytes, after the allocator has returned the free pages it keeps
/// (what stays is memory in use, not the allocator's slack).
double ResidentBytes() {
  ::malloc_trim(0);
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

/// One cycle of every step kind; every object starts it where the scene put it.
const char kCycle[] = R"(  - {move: a, xyz: [1.10, -0.15, 0.72]}
  - {move: b, xyz: [1.15, 0.05, 0.72]}
  - {move: c, xyz: [1.30, -0.05, 0.72]}
  - {move: e, xyz: [1.55, 0.20, 0.72]}
  - observe: 10
  - {pick: a, observe: 3}
  - {stack: a, onto: b, observe: 5}
  - {unstack: a, observe: 3}
  - {put_down: a, observe: 3}
  - {pick: c, observe: 2}
  - {place: c, xyz: [1.40, -0.15, 0.72], observe: 3}
  - {pick: c}
  - {drop: c, observe: 3}
  - {wait: 0.3}
  - {turn_deg: 8}
  - {turn_deg: -8}
  - {drive: 0.04}
  - {drive: -0.04}
  - {remove: d, observe: 2}
  - {add: {id: d, type: yellow_block, xyz: [1.25, 0.25, 0.72]}, observe: 2}
  - {light: 0.6, observe: 2}
  - {light: 1.0}
  - {push: e, impulse: [0.02, 0.0, 0.0], observe: 3}
  - {bump: [0.05, 0.0, 0.0], observe: 3}
  - {pick: a}
  - {slip: a, observe: 5}
  - {drop_frames: 3}
  - {depth_holes: 0.05, observe: 3}
  - {camera_error: {yaw_deg: 1.0}, observe: 2}
  - {camera_error: {yaw_deg: 0.0}}
  - {odometry_drift: {xy: [0.01, 0.0]}, observe: 2}
  - {odometry_drift: {xy: [-0.01, 0.0]}}
)";

TEST(SoakTest, TenThousandFramesOfEveryStepKindKeepTheirMemory) {
  std::string yaml = R"(name: soak
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.10, -0.15, 0.72]}
  - {id: b, type: blue_block, xyz: [1.15, 0.05, 0.72]}
  - {id: c, type: green_block, xyz: [1.30, -0.05, 0.72]}
  - {id: d, type: yellow_block, xyz: [1.25, 0.25, 0.72]}
  - {id: e, type: black_box, xyz: [1.55, 0.20, 0.72]}
steps:
)";
  // Enough cycles for kFrames (a cycle is about 70 frames); the run stops there.
  for (int k = 0; k < 200; ++k) yaml += kCycle;
  const sim::SceneDescription scene =
      sim::ParseScene(yaml, "soak.yaml", harness::ProjectCatalog());

  int frames = 0;
  double warm = 0.0, peak = 0.0, last = 0.0;
  std::string series;  // MB every 1000 frames
  struct Enough {};
  harness::RunOptions options;
  options.keep_frames = false;
  options.on_frame = [&](const harness::FrameRecord&) {
    ++frames;
    last = ResidentBytes();
    if (frames % 1000 == 0) {
      char mb[16];
      std::snprintf(mb, sizeof mb, " %.1f", last / 1e6);
      series += mb;
    }
    if (frames == kWarmUpFrames) warm = last;
    if (frames > kWarmUpFrames) peak = std::max(peak, last);
    if (frames == kFrames) throw Enough{};
  };
  try {
    harness::RunScenario(scene, harness::ProjectCatalog(), options);
  } catch (const Enough&) {
  }
  ASSERT_EQ(frames, kFrames) << "the scene ended before " << kFrames << " frames";
  std::printf("soak: %d frames; resident %.1f MB after %d frames of warm-up, %.1f MB at the "
              "end (%+.2f %%), peak %.1f MB\n",
              frames, warm / 1e6, kWarmUpFrames, last / 1e6, 100.0 * (last / warm - 1.0),
              peak / 1e6);
  std::printf("soak: resident MB every 1000 frames:%s\n", series.c_str());
  EXPECT_LE(last, 1.01 * warm);
}

}  // namespace
