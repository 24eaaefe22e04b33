// The report's top-down map is drawn to scale: the field of view regions of eq. 3 are the
// circles of def_dist and max_dist about the camera cut by the plane the objects stand
// in, and footprints are the boxes' true sizes at the same scale.

#include "scenecheck/harness/html_report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "project_catalog.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;

std::string LastMap(const std::string& html) {
  const std::size_t start = html.rfind("<svg class=\"map\"");
  return html.substr(start, html.find("</svg>", start) - start);
}

/// The radius of the circle of that class in the map.
double RadiusOf(const std::string& svg, const std::string& circle_class) {
  const std::size_t at = svg.find("class=\"" + circle_class + "\"");
  if (at == std::string::npos) return NAN;
  const std::size_t r = svg.find(" r=\"", svg.rfind("<circle", at)) + 4;
  return std::stod(svg.substr(r, svg.find('"', r) - r));
}

TEST(HtmlReportTest, TheMapIsToScaleAndItsFieldOfViewFollowsEquation3) {
  const sim::SceneDescription scene =
      sim::LoadScene(std::string(SCENECHECK_SOURCE_DIR) + "/scenes/stack_failure.yaml",
                     ProjectCatalog());
  const fs::path dir = fs::temp_directory_path() / ("html_report_" + std::to_string(::getpid()));
  kb::WorldModelParams fov;
  fov.def_dist_m = 1.5;  // a circle inside the image's footprint, not only the far one
  fov.max_dist_m = 2.5;
  RunReport report(dir.string(), fov);
  RunOptions options;
  report.Attach(&options);
  const RunResult result = RunScenario(scene, ProjectCatalog(), options);
  report.Write(result, "test");
  std::ifstream in(dir / "index.html");
  std::stringstream html;
  html << in.rdbuf();
  fs::remove_all(dir);

  const std::string map = LastMap(html.str());
  const double r_full = RadiusOf(map, "fov-full");
  const double r_far = RadiusOf(map, "fov-falling");
  // r = s sqrt(d^2 - dz^2) for d = def_dist and max_dist: the scale s and dz follow.
  const double s = std::sqrt((r_far * r_far - r_full * r_full) /
                             (fov.max_dist_m * fov.max_dist_m - fov.def_dist_m * fov.def_dist_m));
  const double dz = std::sqrt(fov.def_dist_m * fov.def_dist_m - std::pow(r_full / s, 2));
  // The camera (1.05 m up) over the blocks' centres (0.75 m), within the mount's offset.
  EXPECT_NEAR(dz, 1.05 - 0.75, 0.06);

  // c never moves: its true footprint is its catalog size at that scale.
  double side_m = 0.0;
  for (const TruthRecord& t : result.frames.back().truth_objects) {
    if (t.id == "c") side_m = t.size_m.x();
  }
  EXPECT_NEAR(side_m, 0.06, 1e-6);  // a blue_block
  const std::size_t c = map.find("<title>true c</title>");
  ASSERT_NE(c, std::string::npos);
  const std::size_t open = map.rfind("points=\"", c) + 8;
  std::stringstream points(map.substr(open, map.find('"', open) - open));
  double x0, y0, x1, y1, x2, y2;
  char comma;
  points >> x0 >> comma >> y0 >> x1 >> comma >> y1 >> x2 >> comma >> y2;
  EXPECT_NEAR(std::hypot(x1 - x0, y1 - y0), side_m * s, 0.15);
  EXPECT_NEAR(std::hypot(x2 - x1, y2 - y1), side_m * s, 0.15);

  // Each believed object of the last frame, filled by its confidence.
  for (const ObjectRecord& o : result.frames.back().objects) {
    std::ostringstream opacity;
    opacity.precision(2);
    opacity << std::fixed << "fill-opacity=\"" << 0.1 + 0.7 * o.confidence << "\"";
    EXPECT_NE(map.find(opacity.str()), std::string::npos) << o.id << " " << opacity.str();
  }
  // on(b,c) at the end: an arrow.
  EXPECT_NE(map.find("class=\"on\" marker-end"), std::string::npos);
}

}  // namespace
}  // namespace scenecheck::harness
