// `run --report` and `eval relations --report`: a static page that a browser shows. The
// page is opened in headless Chromium, as a user would open it from disk: its script
// runs, its screenshot is not blank, and its tables are there.

#include <algorithm>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_support.h"

namespace scenecheck::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSource = SCENECHECK_SOURCE_DIR;

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = 0; (p = text.find(what, p)) != std::string::npos; p += what.size()) ++n;
  return n;
}

class ReportTest : public CliFixture {
 protected:
  /// The page's DOM after its script ran, as headless Chromium has it.
  std::string RenderedDom(const fs::path& page) const {
    const fs::path out = dir_ / "dom.html", profile = dir_ / "profile";
    const std::string cmd = "chromium --headless --no-sandbox --disable-gpu "
                            "--disable-dev-shm-usage --user-data-dir=" + profile.string() +
                            " --virtual-time-budget=3000 --dump-dom 'file://" + page.string() +
                            "' >" + out.string() + " 2>/dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return Slurp(out);
  }
};

TEST_F(ReportTest, ARunsReportOpensInABrowserWithItsTablesAndPictures) {
  const fs::path report = dir_ / "report";
  const Outcome o =
      Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml --report " + report.string());
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  EXPECT_THAT(o.out, HasSubstr("report: " + report.string() + "/index.html (76 frames"));
  const std::string html = Slurp(report / "index.html");
  // The expectations of the scene, one row each; one map per frame, each frame's overlay.
  EXPECT_EQ(Count(html, "<tr class=\"expect\">"), 5);
  EXPECT_EQ(Count(html, "<svg class=\"map\""), 76);
  EXPECT_TRUE(fs::exists(report / "frames" / "000075.jpg"));
  EXPECT_THAT(html, HasSubstr("<svg id=\"confidence\""));
  EXPECT_THAT(html, HasSubstr("<svg id=\"timeline\""));
  // a falls at step 5: the KB first still believes on(a,b), which is not true.
  EXPECT_THAT(html, HasSubstr("StackFailure"));

  // The browser ran the page's script: the last frame's facts are listed, and its label.
  const std::string dom = RenderedDom(report / "index.html");
  EXPECT_THAT(dom, HasSubstr("frame 75 (step 6"));
  EXPECT_THAT(dom, HasSubstr("<li>on(b,c)</li>"));

  const fs::path shot = dir_ / "shot.png";
  const std::string cmd = kSource + "/tools/screenshot-report.sh " + (report / "index.html").string() +
                          " " + shot.string() + " 1200,1400";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const cv::Mat image = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1200);
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, sd;
  cv::meanStdDev(grey, mean, sd);
  EXPECT_GT(sd[0], 20.0) << "a blank page";
  // Colour is drawn: the overlay, the green PASS, the coloured footprints.
  cv::Mat hsv;
  cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> channels;
  cv::split(hsv, channels);
  EXPECT_GT(cv::countNonZero(channels[1] > 80), image.total() / 100);
}

TEST_F(ReportTest, AnEvalReportHasItsTablesAndEveryScene) {
  const fs::path report = dir_ / "report";
  const Outcome o = Cli("eval relations --scenes 3 --frames 3 --settle-frames 1 --report " +
                        report.string());
  ASSERT_TRUE(o.status == 0 || o.status == 1) << o.out << o.err;
  const std::string dom = RenderedDom(report / "index.html");
  EXPECT_THAT(dom, HasSubstr("<table id=\"accepted\">"));
  EXPECT_THAT(dom, HasSubstr("<table id=\"scenes\">"));
  for (const char* predicate : {"on", "stable", "clear", "on_table", "near"}) {
    EXPECT_THAT(dom, HasSubstr(std::string("<tr><td>") + predicate + "</td>"));
  }
  EXPECT_EQ(Count(dom, "</td><td>towers</td>"), 1);
  EXPECT_EQ(Count(dom, "</td><td>near</td>"), 1);
  EXPECT_EQ(Count(dom, "</td><td>free</td>"), 1);
}

TEST_F(ReportTest, AReportFolderThatHoldsSomethingElseIsRefusedBeforeTheRun) {
  const fs::path report = dir_ / "report";
  fs::create_directories(report);
  Write("report/notes.txt", "mine");
  const Outcome o =
      Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml --report " + report.string());
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("exists and is not an earlier output folder (no index.html)"));
  EXPECT_EQ(Slurp(report / "notes.txt"), "mine");
  EXPECT_FALSE(fs::exists(report / "index.html"));
}

}  // namespace
}  // namespace scenecheck::testing
