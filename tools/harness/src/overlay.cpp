#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenecheck/harness/report.h"
#include "scenecheck/perception/output_file.h"
#include "scenecheck/sim/image_file.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;

/// The 8 corners of a gravity-aligned box (centre, size, yaw about z) in W.
std::vector<Eigen::Vector3d> Corners(const Eigen::Vector3d& c, const Eigen::Vector3d& size,
                                     double yaw) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    out.push_back(c + R * s.cwiseProduct(size));
  }
  return out;
}

std::string Numbered(const std::string& dir, const char* sub, int frame) {
  std::ostringstream name;
  name << dir << '/' << sub << '/' << std::setw(6) << std::setfill('0') << frame << ".png";
  return name.str();
}

// The rejections worth drawing: one per segment on which nothing was verified (why no
// object was recognised there), the most similar of them, and every failed split. On a
// segment whose object was verified the other types' templates fail as they should.
std::vector<const RejectionRecord*> DrawnRejections(const FrameRecord& record) {
  std::set<int> verified;
  for (const DetectionRecord& d : record.detections) {
    if (d.source == "linemod_hs") verified.insert(d.segment);
  }
  std::vector<const RejectionRecord*> out;
  std::map<int, const RejectionRecord*> best;  // per segment
  for (const RejectionRecord& x : record.rejections) {
    if (x.stage == "split") {
      out.push_back(&x);
    } else if (verified.count(x.segment) == 0) {
      const RejectionRecord*& b = best[x.segment];
      if (b == nullptr || x.score > b->score) b = &x;
    }
  }
  for (const auto& [segment, x] : best) out.push_back(x);
  return out;
}

// What perception turned down, in orange: the region and "type: reason".
void DrawRejections(const FrameRecord& record, cv::Mat* out) {
  const cv::Scalar orange(0, 140, 255);
  for (const RejectionRecord* x : DrawnRejections(record)) {
    const cv::Rect roi(x->roi_px[0], x->roi_px[1], x->roi_px[2], x->roi_px[3]);
    if (roi.area() <= 0) continue;
    cv::rectangle(*out, roi, orange, 1, cv::LINE_4);
    const std::string text = (x->type ? *x->type + ": " : std::string()) + x->reason;
    const cv::Point at(roi.x, std::min(out->rows - 2, roi.y + roi.height + 10));
    cv::putText(*out, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.35, orange, 1, cv::LINE_AA);
  }
}

}  // namespace

namespace {

// Projects p_W into the image; false behind the camera.
bool Project(const Eigen::Isometry3d& X_CW, const perception::CameraIntrinsics& K,
             const Eigen::Vector3d& p_W, cv::Point* px) {
  const Eigen::Vector3d p_C = X_CW * p_W;
  if (p_C.z() <= 0.05) return false;
  const Eigen::Vector2d uv = K.Project(p_C);
  *px = cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  return true;
}

// Every KB object's box and "name confidence", in the colour colour_of gives it.
template <typename ColourOf>
void DrawBoxes(const FrameRecord& record, const Eigen::Isometry3d& X_WC,
               const perception::CameraIntrinsics& K, ColourOf&& colour_of, cv::Mat* out) {
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  static const int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                    {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const ObjectRecord& o : record.objects) {
    const cv::Scalar colour = colour_of(o);
    const auto corners = Corners(o.xyz_m, o.size_m, o.yaw_rad);
    std::vector<cv::Point> px(8);
    bool ok = true;
    for (int i = 0; i < 8; ++i) ok = ok && Project(X_CW, K, corners[i], &px[i]);
    if (!ok) continue;
    for (const auto& e : kEdges) cv::line(*out, px[e[0]], px[e[1]], colour, 1, cv::LINE_AA);
    cv::Point label;
    if (Project(X_CW, K, o.xyz_m + Eigen::Vector3d(0, 0, 0.5 * o.size_m.z() + 0.01), &label)) {
      std::ostringstream text;
      text << o.id << ' ' << std::fixed << std::setprecision(2) << o.confidence;
      cv::putText(*out, text.str(), label, cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
    }
  }
}

}  // namespace

cv::Mat DrawOverlay(const FrameRecord& record, const sim::CapturedFrame& capture,
                    const perception::CameraIntrinsics& K) {
  cv::Mat out = capture.images.bgr.clone();
  DrawRejections(record, &out);
  DrawBoxes(record, capture.X_WC, K,
            [](const ObjectRecord& o) {
              const bool matched = o.id.rfind("kb", 0) != 0;
              return matched ? cv::Scalar(60, 220, 60) : cv::Scalar(40, 40, 230);
            },
            &out);
  const Eigen::Isometry3d X_CW = capture.X_WC.inverse();
  for (const TruthRecord& t : record.truth_objects) {
    cv::Point c;
    if (!t.held && Project(X_CW, K, t.xyz_m, &c)) {
      cv::drawMarker(out, c, cv::Scalar(255, 255, 255), cv::MARKER_CROSS, 8, 1);
    }
  }
  return out;
}

cv::Mat DrawRecordingOverlay(const FrameRecord& record, const cv::Mat& bgr,
                             const Eigen::Isometry3d& X_WC, const perception::CameraIntrinsics& K) {
  cv::Mat out = bgr.clone();
  DrawRejections(record, &out);
  DrawBoxes(record, X_WC, K, [](const ObjectRecord&) { return cv::Scalar(0, 220, 255); }, &out);
  return out;
}

cv::Mat DrawTopDownMap(const FrameRecord& record, const Eigen::Isometry3d& X_WC) {
  constexpr int kSizePx = 480;
  constexpr double kPxPerM = 400.0;  // 2.5 mm a pixel: 1.2 m across
  cv::Mat out(kSizePx, kSizePx, CV_8UC3, cv::Scalar(40, 40, 40));
  // Centred on the objects (or in front of the camera), x of W up the image.
  Eigen::Vector2d centre = X_WC.translation().head<2>() +
                           0.8 * (X_WC.linear() * Eigen::Vector3d::UnitZ()).head<2>().normalized();
  if (!record.objects.empty()) {
    centre.setZero();
    for (const ObjectRecord& o : record.objects) centre += o.xyz_m.head<2>();
    centre /= static_cast<double>(record.objects.size());
  }
  auto to_px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(0.5 * kSizePx - kPxPerM * (p.y() - centre.y()))),
                     static_cast<int>(std::lround(0.5 * kSizePx - kPxPerM * (p.x() - centre.x()))));
  };
  for (int k = -5; k <= 5; ++k) {  // a 10 cm grid
    const Eigen::Vector2d a = centre + Eigen::Vector2d(0.1 * k, -1.0), b = centre + Eigen::Vector2d(0.1 * k, 1.0);
    const Eigen::Vector2d c = centre + Eigen::Vector2d(-1.0, 0.1 * k), d = centre + Eigen::Vector2d(1.0, 0.1 * k);
    cv::line(out, to_px(a), to_px(b), cv::Scalar(70, 70, 70), 1);
    cv::line(out, to_px(c), to_px(d), cv::Scalar(70, 70, 70), 1);
  }
  for (const ObjectRecord& o : record.objects) {
    const auto corners = Corners(o.xyz_m, o.size_m, o.yaw_rad);
    std::vector<cv::Point> poly{to_px(corners[0].head<2>()), to_px(corners[1].head<2>()),
                                to_px(corners[3].head<2>()), to_px(corners[2].head<2>())};
    // Brighter the higher its top: what stands on what shows.
    const int shade = static_cast<int>(std::clamp(120.0 + 600.0 * o.size_m.z(), 120.0, 255.0));
    cv::polylines(out, poly, /*isClosed=*/true, cv::Scalar(0, shade, shade), 1, cv::LINE_AA);
    std::ostringstream text;
    text << o.id << ' ' << std::fixed << std::setprecision(2) << o.xyz_m.z() + 0.5 * o.size_m.z();
    cv::putText(out, text.str(), to_px(o.xyz_m.head<2>()), cv::FONT_HERSHEY_SIMPLEX, 0.35,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  cv::drawMarker(out, to_px(X_WC.translation().head<2>()), cv::Scalar(255, 200, 0),
                 cv::MARKER_TRIANGLE_UP, 10, 1);
  return out;
}

void WritePng(const std::string& path, const cv::Mat& image) {
  const std::vector<std::uint8_t> bytes = sim::EncodePng(image, 1);
  perception::WriteOutputFile(path, std::string(bytes.begin(), bytes.end()));
}

void PrepareOutputDir(const std::string& dir) {
  std::error_code ec;
  for (const char* sub : {"rgb", "depth", "instance", "overlay"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec) throw std::runtime_error(dir + ": cannot create output folder: " + ec.message());
  }
}

void WriteFrameImages(const std::string& dir, const FrameRecord& record,
                      const sim::CapturedFrame& capture, const perception::CameraIntrinsics& K) {
  cv::Mat depth_mm;
  capture.images.depth.convertTo(depth_mm, CV_16UC1, 1000.0);
  WritePng(Numbered(dir, "rgb", record.frame), capture.images.bgr);
  WritePng(Numbered(dir, "depth", record.frame), depth_mm);
  WritePng(Numbered(dir, "instance", record.frame), capture.images.instance);
  WritePng(Numbered(dir, "overlay", record.frame), DrawOverlay(record, capture, K));
}

void RecordFramesTo(const std::string& dir, RunOptions* run) {
  PrepareOutputDir(dir);
  run->on_capture = [dir](const FrameRecord& rec, const sim::CapturedFrame& cap,
                          const perception::CameraIntrinsics& K) {
    WriteFrameImages(dir, rec, cap, K);
  };
}

}  // namespace scenecheck::harness
