// index.html of a run or an evaluation. The SVG is written here, by hand: the pictures
// are polygons, lines, circles and text, which a few lines of formatting write faster
// than any library would be set up, with no dependency to install or keep.

#include "scenecheck/harness/html_report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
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
using Clock = std::chrono::steady_clock;

std::string Escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Num(double v, int decimals = 1) {
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", decimals, v);
  return s;
}

std::string FrameImage(int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frames/%06d.jpg", frame);
  return name;
}

/// A colour per object name, the same in every picture of the page.
std::string ColourOf(const std::string& name) {
  static const char* kPalette[] = {"#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4",
                                   "#42d4f4", "#f032e6", "#bfef45", "#469990", "#9a6324",
                                   "#800000", "#808000"};
  return kPalette[std::hash<std::string>{}(name) % (sizeof kPalette / sizeof *kPalette)];
}

// --- the top-down map ----------------------------------------------------------------

/// The world rectangle every map of the run shows, and its scale (x of W up the page).
struct MapFrame {
  double x_min = 0, x_max = 1, y_min = -0.5, y_max = 0.5;
  double px_per_m = 400;
  double width() const { return (y_max - y_min) * px_per_m; }
  double height() const { return (x_max - x_min) * px_per_m; }
  std::string At(const Eigen::Vector2d& p) const {
    return Num((y_max - p.y()) * px_per_m) + "," + Num((x_max - p.x()) * px_per_m);
  }
  Eigen::Vector2d Px(const Eigen::Vector2d& p) const {
    return {(y_max - p.y()) * px_per_m, (x_max - p.x()) * px_per_m};
  }
};

MapFrame MapFrameOf(const std::vector<FrameRecord>& frames) {
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  auto add = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& size) {
    const double r = 0.5 * size.head<2>().norm();
    lo = lo.cwiseMin(c.head<2>() - Eigen::Vector2d(r, r));
    hi = hi.cwiseMax(c.head<2>() + Eigen::Vector2d(r, r));
  };
  for (const FrameRecord& f : frames) {
    for (const TruthRecord& t : f.truth_objects) add(t.xyz_m, t.size_m);
    for (const ObjectRecord& o : f.objects) add(o.xyz_m, o.size_m);
  }
  MapFrame m;
  if (lo.x() > hi.x()) return m;
  constexpr double kPadM = 0.12;
  m.x_min = lo.x() - kPadM;
  m.x_max = hi.x() + kPadM;
  m.y_min = lo.y() - kPadM;
  m.y_max = hi.y() + kPadM;
  m.px_per_m = 440.0 / std::max({m.x_max - m.x_min, m.y_max - m.y_min, 0.2});
  return m;
}

std::string Footprint(const MapFrame& m, const Eigen::Vector3d& c, const Eigen::Vector3d& size,
                      double yaw) {
  const Eigen::Rotation2Dd R(yaw);
  std::string points;
  for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const Eigen::Vector2d corner =
        c.head<2>() + R * Eigen::Vector2d(0.5 * sx * size.x(), 0.5 * sy * size.y());
    points += m.At(corner) + " ";
  }
  return points;
}

/// Eq. 3's regions on the plane z = h: the image's footprint there (the margin kept),
/// with full expectation within def_dist of the camera and falling to none at max_dist.
std::string FieldOfView(const MapFrame& m, const kb::View& view, const kb::WorldModelParams& p,
                        double h, const std::string& id) {
  const perception::CameraIntrinsics& K = view.K;
  const Eigen::Vector3d c = view.X_WC.translation();
  const double e = p.fov_margin_px - 0.5;
  std::string polygon;
  for (const auto& [u, v] : {std::pair{e, e}, {K.width() - 1 - e, e},
                             {K.width() - 1 - e, K.height() - 1 - e}, {e, K.height() - 1 - e}}) {
    const Eigen::Vector3d d =
        view.X_WC.linear() * Eigen::Vector3d((u - K.cx()) / K.fx(), (v - K.cy()) / K.fy(), 1.0);
    const double t = d.z() < -1e-6 ? (h - c.z()) / d.z() : -1.0;
    const Eigen::Vector3d hit = t > 0 ? Eigen::Vector3d(c + t * d)
                                      : Eigen::Vector3d(c + 2.0 * p.max_dist_m * d.normalized());
    polygon += m.At(hit.head<2>()) + " ";
  }
  const double dz = std::abs(c.z() - h);
  auto radius = [&](double d) { return d > dz ? std::sqrt(d * d - dz * dz) * m.px_per_m : 0.0; };
  const Eigen::Vector2d cam = m.Px(c.head<2>());
  std::ostringstream s;
  s << "<clipPath id=\"" << id << "\"><polygon points=\"" << polygon << "\"/></clipPath>"
    << "<g clip-path=\"url(#" << id << ")\"><circle cx=\"" << Num(cam.x()) << "\" cy=\""
    << Num(cam.y()) << "\" r=\"" << Num(radius(p.max_dist_m))
    << "\" class=\"fov-falling\"/><circle cx=\"" << Num(cam.x()) << "\" cy=\"" << Num(cam.y())
    << "\" r=\"" << Num(radius(p.def_dist_m)) << "\" class=\"fov-full\"/></g>"
    << "<polygon points=\"" << polygon << "\" class=\"fov-edge\"/>";
  return s.str();
}

/// Names inside a fact: "on(a,b)" -> {"a", "b"}.
std::vector<std::string> ArgsOf(const std::string& fact) {
  std::vector<std::string> args;
  const std::size_t open = fact.find('(');
  if (open == std::string::npos) return args;
  std::stringstream in(fact.substr(open + 1, fact.size() - open - 2));
  for (std::string a; std::getline(in, a, ',');) args.push_back(a);
  return args;
}

std::string Relations(const MapFrame& m, const FrameRecord& f) {
  std::map<std::string, Eigen::Vector2d> at;
  for (const ObjectRecord& o : f.objects) at[o.id] = m.Px(o.xyz_m.head<2>());
  std::ostringstream s;
  for (const std::string& fact : f.believed) {
    const bool on = fact.rfind("on(", 0) == 0, near = fact.rfind("near(", 0) == 0;
    const std::vector<std::string> args = ArgsOf(fact);
    if ((!on && !near) || args.size() != 2 || !at.count(args[0]) || !at.count(args[1])) continue;
    const Eigen::Vector2d a = at[args[0]], b = at[args[1]];
    if (near) {
      s << "<line x1=\"" << Num(a.x()) << "\" y1=\"" << Num(a.y()) << "\" x2=\"" << Num(b.x())
        << "\" y2=\"" << Num(b.y()) << "\" class=\"near\"/>";
      continue;
    }
    // A top straight above its support: a short arrow bent aside, so that it shows.
    const Eigen::Vector2d mid = 0.5 * (a + b) + Eigen::Vector2d(18, -18);
    s << "<path d=\"M" << Num(a.x()) << "," << Num(a.y()) << " Q" << Num(mid.x()) << ","
      << Num(mid.y()) << " " << Num(b.x() + 3) << "," << Num(b.y() + 3)
      << "\" class=\"on\" marker-end=\"url(#arrow)\"/>";
  }
  return s.str();
}

std::string MapSvg(const MapFrame& m, const FrameRecord& f, const kb::View* view,
                   const kb::WorldModelParams& fov, bool shown) {
  std::ostringstream s;
  s << "<svg class=\"map\" data-frame=\"" << f.frame << "\" width=\"" << Num(m.width())
    << "\" height=\"" << Num(m.height()) << "\"" << (shown ? "" : " style=\"display:none\"")
    << ">";
  double h = 0.0;
  int n = 0;
  for (const TruthRecord& t : f.truth_objects) h += t.xyz_m.z(), ++n;
  if (n == 0) {
    for (const ObjectRecord& o : f.objects) h += o.xyz_m.z(), ++n;
  }
  if (view != nullptr && n > 0) {
    s << FieldOfView(m, *view, fov, h / n, "fov" + std::to_string(f.frame));
  }
  for (const TruthRecord& t : f.truth_objects) {
    s << "<polygon points=\"" << Footprint(m, t.xyz_m, t.size_m, t.yaw_rad)
      << "\" class=\"truth\"><title>true " << Escape(t.id) << "</title></polygon>";
  }
  for (const ObjectRecord& o : f.objects) {
    const Eigen::Vector2d c = m.Px(o.xyz_m.head<2>());
    s << "<polygon points=\"" << Footprint(m, o.xyz_m, o.size_m, o.yaw_rad)
      << "\" class=\"belief\" fill=\"" << ColourOf(o.id) << "\" fill-opacity=\""
      << Num(0.1 + 0.7 * o.confidence, 2) << "\" stroke=\"" << ColourOf(o.id) << "\"><title>"
      << Escape(o.id) << " " << Escape(o.type.value_or("unknown")) << ", confidence "
      << Num(o.confidence, 2) << ", top " << Num(o.xyz_m.z() + 0.5 * o.size_m.z(), 3)
      << " m</title></polygon><text x=\"" << Num(c.x()) << "\" y=\"" << Num(c.y() + 4)
      << "\">" << Escape(o.id) << "</text>";
  }
  s << Relations(m, f) << "</svg>";
  return s.str();
}

// --- confidence over time and the fact timeline --------------------------------------

constexpr double kLabelPx = 170.0;

double FrameWidthPx(std::size_t frames) {
  return std::clamp(900.0 / std::max<std::size_t>(frames, 1), 1.0, 12.0);
}

std::string StepLines(const std::vector<FrameRecord>& frames, double w, double height) {
  std::ostringstream s;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (i > 0 && frames[i].step == frames[i - 1].step) continue;
    const double x = kLabelPx + w * static_cast<double>(i);
    s << "<line x1=\"" << Num(x) << "\" y1=\"0\" x2=\"" << Num(x) << "\" y2=\"" << Num(height)
      << "\" class=\"step\"/><text x=\"" << Num(x + 2) << "\" y=\"10\" class=\"small\">step "
      << frames[i].step << "</text>";
  }
  return s.str();
}

std::string ConfidenceSvg(const std::vector<FrameRecord>& frames) {
  const double w = FrameWidthPx(frames.size()), plot_h = 160.0, top = 16.0;
  std::map<std::string, std::vector<std::pair<std::size_t, double>>> series;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (const ObjectRecord& o : frames[i].objects) series[o.id].emplace_back(i, o.confidence);
  }
  const double width = kLabelPx + w * static_cast<double>(frames.size()) + 10;
  const double height = top + plot_h + 20 + 14.0 * static_cast<double>(series.size());
  std::ostringstream s;
  s << "<svg id=\"confidence\" width=\"" << Num(width) << "\" height=\"" << Num(height) << "\">"
    << StepLines(frames, w, top + plot_h);
  for (const double c : {0.0, 0.5, 1.0}) {
    const double y = top + plot_h * (1.0 - c);
    s << "<line x1=\"" << kLabelPx << "\" y1=\"" << Num(y) << "\" x2=\"" << Num(width - 10)
      << "\" y2=\"" << Num(y) << "\" class=\"grid\"/><text x=\"" << Num(kLabelPx - 28)
      << "\" y=\"" << Num(y + 4) << "\" class=\"small\">" << Num(c, 1) << "</text>";
  }
  int row = 0;
  for (const auto& [name, points] : series) {
    s << "<g stroke=\"" << ColourOf(name) << "\"><title>" << Escape(name) << "</title>";
    std::string path;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const bool gap = k == 0 || points[k].first != points[k - 1].first + 1;
      path += (gap ? "M" : "L") + Num(kLabelPx + w * (points[k].first + 0.5)) + "," +
              Num(top + plot_h * (1.0 - points[k].second)) + " ";
    }
    s << "<path d=\"" << path << "\" class=\"series\"/></g>";
    const double y = top + plot_h + 20 + 14.0 * row++;
    s << "<rect x=\"" << Num(kLabelPx) << "\" y=\"" << Num(y - 8) << "\" width=\"10\" height=\"8\""
      << " fill=\"" << ColourOf(name) << "\"/><text x=\"" << Num(kLabelPx + 14) << "\" y=\""
      << Num(y) << "\" class=\"small\">" << Escape(name) << "</text>";
  }
  s << "</svg>";
  return s.str();
}

/// Each compared fact believed or true in some frame: a row, coloured per frame by
/// agreement (believed and true), unexpected (believed, not true) or missing.
std::string TimelineSvg(const std::vector<FrameRecord>& frames) {
  std::set<std::string> facts;
  for (const FrameRecord& f : frames) {
    for (const auto& x : f.believed) {
      if (IsComparedFact(x)) facts.insert(x);
    }
    for (const auto& x : f.truth) {
      if (IsComparedFact(x)) facts.insert(x);
    }
  }
  const double w = FrameWidthPx(frames.size()), row_h = 13.0, top = 14.0;
  const double width = kLabelPx + w * static_cast<double>(frames.size()) + 10;
  const double height = top + row_h * static_cast<double>(facts.size()) + 4;
  std::ostringstream s;
  s << "<svg id=\"timeline\" width=\"" << Num(width) << "\" height=\"" << Num(height) << "\">"
    << StepLines(frames, w, height);
  int row = 0;
  for (const std::string& fact : facts) {
    const double y = top + row_h * row++;
    s << "<text x=\"2\" y=\"" << Num(y + 10) << "\" class=\"small\">" << Escape(fact) << "</text>";
    auto state = [&](const FrameRecord& f) {
      const bool b = std::binary_search(f.believed.begin(), f.believed.end(), fact);
      const bool t = std::find(f.truth.begin(), f.truth.end(), fact) != f.truth.end();
      return b && t ? "agree" : b ? "unexpected" : t ? "missing" : "";
    };
    for (std::size_t i = 0; i < frames.size();) {
      const std::string kind = state(frames[i]);
      std::size_t j = i + 1;
      while (j < frames.size() && state(frames[j]) == kind) ++j;
      if (!kind.empty()) {
        s << "<rect x=\"" << Num(kLabelPx + w * i) << "\" y=\"" << Num(y + 1) << "\" width=\""
          << Num(w * (j - i)) << "\" height=\"" << Num(row_h - 2) << "\" class=\"" << kind
          << "\"><title>" << Escape(fact) << ": " << kind << ", frames " << frames[i].frame
          << "-" << frames[j - 1].frame << "</title></rect>";
      }
      i = j;
    }
  }
  s << "</svg>";
  return s.str();
}

// --- the page -------------------------------------------------------------------------

const char* kStyle = R"(
body { font: 14px/1.4 sans-serif; margin: 16px 24px; color: #222; background: #fafafa; }
h1 { font-size: 20px; } h2 { font-size: 16px; margin-top: 28px; }
table { border-collapse: collapse; margin: 8px 0; }
td, th { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #eee; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #1a7f37; font-weight: bold; } .fail { color: #c62828; font-weight: bold; }
.viewer { display: flex; gap: 16px; align-items: flex-start; flex-wrap: wrap; }
.viewer img { border: 1px solid #999; } .viewer > div { max-width: 480px; }
#facts { min-width: 220px; margin: 0; }
svg { background: #fff; border: 1px solid #ccc; }
svg text { font: 11px sans-serif; fill: #222; } svg text.small { font-size: 10px; }
.map text { text-anchor: middle; font-weight: bold; }
.truth { fill: none; stroke: #555; stroke-dasharray: 4 3; stroke-width: 1; }
.belief { stroke-width: 1.5; }
.fov-falling { fill: #1565c0; fill-opacity: 0.07; } .fov-full { fill: #1565c0; fill-opacity: 0.12; }
.fov-edge { fill: none; stroke: #1565c0; stroke-opacity: 0.4; stroke-dasharray: 2 2; }
.on { fill: none; stroke: #222; stroke-width: 1.5; } .near { stroke: #888; stroke-dasharray: 5 3; }
.grid { stroke: #ddd; } .step { stroke: #bbb; stroke-dasharray: 2 2; }
.series { fill: none; stroke-width: 1.5; }
.agree { fill: #66bb6a; } .unexpected { fill: #e53935; } .missing { fill: #ffa726; }
.legend span { display: inline-block; width: 12px; height: 10px; margin: 0 4px 0 12px; }
#facts li.unexpected { color: #c62828; } #facts li.missing { color: #e65100; }
)";

const char* kScript = R"(
const frames = JSON.parse(document.getElementById('frames-data').textContent);
const slider = document.getElementById('frame');
const maps = document.querySelectorAll('svg.map');
function show(i) {
  const f = frames[i];
  document.getElementById('overlay').src = f.img;
  maps.forEach((m, k) => { m.style.display = k === i ? '' : 'none'; });
  document.getElementById('frame-label').textContent =
    'frame ' + f.frame + ' (step ' + f.step + ', t = ' + f.t.toFixed(2) + ' s): agreement ' +
    (100 * f.agreement).toFixed(0) + ' %';
  const list = document.getElementById('facts');
  list.innerHTML = '';
  const add = (fact, cls, note) => {
    const li = document.createElement('li');
    li.textContent = fact + note;
    if (cls) li.className = cls;
    list.appendChild(li);
  };
  f.believed.forEach(x => add(x, f.unexpected.includes(x) ? 'unexpected' : '',
                              f.unexpected.includes(x) ? '  (not true)' : ''));
  f.missing.forEach(x => add(x, 'missing', '  (true, not believed)'));
}
slider.addEventListener('input', () => show(Number(slider.value)));
show(Number(slider.value));
)";

std::string Head(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
         Escape(title) + "</title><style>" + kStyle + "</style></head><body>\n<h1>" +
         Escape(title) + "</h1>\n<svg width=\"0\" height=\"0\" style=\"position:absolute\">"
         "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" "
         "markerWidth=\"7\" markerHeight=\"7\" orient=\"auto-start-reverse\"><path "
         "d=\"M0,0 L10,5 L0,10 z\" fill=\"#222\"/></marker></defs></svg>\n";
}

std::string Joined(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : " ") + Escape(x);
  return out;
}

std::string ExpectsTable(const RunResult& r) {
  std::ostringstream s;
  s << "<h2>Expectations</h2><table id=\"expects\"><tr><th>#</th><th>line</th><th>after step"
       "</th><th>result</th><th>missing</th><th>unexpected</th><th>not failed</th></tr>\n";
  for (const ExpectRecord& e : r.expects) {
    s << "<tr class=\"expect\"><td class=\"num\">" << e.index + 1 << "</td><td class=\"num\">"
      << e.line << "</td><td class=\"num\">" << e.after_step << "</td><td class=\""
      << (e.ok ? "pass\">ok" : "fail\">FAILED") << "</td><td>" << Joined(e.missing) << "</td><td>"
      << Joined(e.unexpected) << "</td><td>" << Joined(e.not_failed) << "</td></tr>\n";
  }
  s << "</table>\n<h2>Failed actions</h2><table id=\"failures\"><tr><th>step</th><th>kind</th>"
       "<th>expected</th><th>what happened</th><th>the KB's state before (eq. 1)</th></tr>\n";
  for (const FailureRecord& f : r.failures) {
    s << "<tr><td class=\"num\">" << f.step << "</td><td>" << Escape(f.kind) << "</td><td>"
      << (f.expected ? "yes" : "<span class=\"fail\">NO</span>") << "</td><td>"
      << Escape(f.detail) << "</td><td>" << Joined(f.context) << "</td></tr>\n";
  }
  s << "</table>\n";
  return s.str();
}

std::string FramesData(const std::vector<FrameRecord>& frames) {
  nlohmann::json data = nlohmann::json::array();
  for (const FrameRecord& f : frames) {
    data.push_back({{"frame", f.frame}, {"step", f.step}, {"t", f.t_s},
                    {"agreement", f.agreement}, {"img", FrameImage(f.frame)},
                    {"believed", f.believed}, {"missing", f.missing},
                    {"unexpected", f.unexpected}});
  }
  std::string json = data.dump();
  // Inside <script>: no "</" may end the element early.
  for (std::size_t p = 0; (p = json.find("</", p)) != std::string::npos;) json.replace(p, 2, "<\\/");
  return json;
}

void WritePage(const std::string& dir, const std::string& html) {
  const std::string path = (fs::path(dir) / "index.html").string();
  perception::WriteOutputFile(path, html);
}

}  // namespace

RunReport::RunReport(std::string dir, const kb::WorldModelParams& fov)
    : dir_(std::move(dir)), fov_(fov) {
  std::error_code ec;
  fs::create_directories(fs::path(dir_) / "frames", ec);
  if (ec) throw std::runtime_error(dir_ + ": cannot create the report folder: " + ec.message());
}

void RunReport::Attach(RunOptions* run) {
  run->keep_frames = true;
  auto chained = run->on_capture;
  run->on_capture = [this, chained](const FrameRecord& rec, const sim::CapturedFrame& capture,
                                    const perception::CameraIntrinsics& K) {
    if (chained) chained(rec, capture, K);
    const auto t0 = Clock::now();
    cv::Mat overlay = DrawOverlay(rec, capture, K), half;
    cv::resize(overlay, half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    const std::vector<std::uint8_t> jpeg = sim::EncodeJpeg(half, 80);
    perception::WriteOutputFile((fs::path(dir_) / FrameImage(rec.frame)).string(),
                                std::string(jpeg.begin(), jpeg.end()));
    kb::View view;
    view.K = K;
    view.X_WC = capture.X_WC;
    views_.push_back(view);
    images_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
}

void RunReport::Write(const RunResult& r, const std::string& title) const {
  const std::vector<FrameRecord>& frames = r.frames;
  double agreement = 0.0;
  for (const FrameRecord& f : frames) agreement += f.agreement;
  std::ostringstream s;
  s << Head(title) << "<p>Result: <span class=\"" << (r.ok ? "pass\">PASS" : "fail\">FAIL")
    << "</span>, mean agreement of belief with truth " << Num(frames.empty() ? 0 : 100.0 * agreement / frames.size())
    << " % over " << frames.size() << " frames.</p>\n"
    << ExpectsTable(r);
  if (!frames.empty()) {
    const MapFrame m = MapFrameOf(frames);
    s << "<h2>Frames</h2><p><input type=\"range\" id=\"frame\" min=\"0\" max=\""
      << frames.size() - 1 << "\" value=\"" << frames.size() - 1
      << "\" style=\"width:600px\"> <span id=\"frame-label\"></span></p>\n"
      << "<div class=\"viewer\"><img id=\"overlay\" alt=\"overlay\" src=\""
      << FrameImage(frames.back().frame) << "\"><div>";
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const kb::View* view = i < views_.size() ? &views_[i] : nullptr;
      s << MapSvg(m, frames[i], view, fov_, i + 1 == frames.size()) << "\n";
    }
    s << "<p class=\"legend\">the KB's footprints (opacity: confidence), true ones dashed; "
         "arrow: on; dashed line: near; blue: the camera's field of view (eq. 3: darker, full "
         "expectation up to " << Num(fov_.def_dist_m, 2) << " m)</p></div><ul id=\"facts\"></ul>"
         "</div>\n<h2>Confidence over time</h2>\n" << ConfidenceSvg(frames)
      << "\n<h2>Facts: believed against true</h2><p class=\"legend\"><span class=\"agree\" "
         "style=\"background:#66bb6a\"></span>believed and true<span style=\"background:#e53935"
         "\"></span>believed, not true<span style=\"background:#ffa726\"></span>true, not "
         "believed</p>\n" << TimelineSvg(frames)
      << "\n<script type=\"application/json\" id=\"frames-data\">" << FramesData(frames)
      << "</script>\n<script>" << kScript << "</script>\n";
  }
  s << "</body></html>\n";
  WritePage(dir_, s.str());
}

void WriteRelationsReport(const std::string& dir, const RelationsReport& report) {
  const RelationsEvalOptions& options = report.options;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the report folder: " + ec.message());
  std::ostringstream s;
  s << Head("eval relations: " + options.mix + " mix, " + std::to_string(report.scenes) +
            " scenes, seed " + std::to_string(options.seed) +
            (options.shard_count > 1 ? ", shard " + std::to_string(options.shard_index) + "/" +
                                           std::to_string(options.shard_count)
                                     : std::string()) +
            (report.stack == "paper" ? std::string() : ", stack " + report.stack))
    << "<p>Every frame after the first " << options.settle_frames << " of " << options.frames
    << " is scored; " << report.redrawn() << " draws were replaced (an object all but hidden)."
    << "</p>\n";
  auto table = [&](const char* id, const char* caption, const RelationsTable& t) {
    s << "<h2>" << caption << "</h2><table id=\"" << id << "\"><tr><th>predicate</th><th>"
         "precision</th><th>recall</th><th>F</th><th>F, every near fact</th><th>tp</th><th>fp"
         "</th><th>fn</th></tr>\n";
    for (std::size_t i = 0; i < t.predicates.size(); ++i) {
      const auto& [name, p] = t.predicates[i];
      const double all = i < t.with_boundary.size() ? t.with_boundary[i].second.f1() : p.f1();
      s << "<tr><td>" << Escape(name) << "</td><td class=\"num\">" << Num(100 * p.precision())
        << "</td><td class=\"num\">" << Num(100 * p.recall()) << "</td><td class=\"num\">"
        << Num(100 * p.f1()) << "</td><td class=\"num\">" << Num(100 * all)
        << "</td><td class=\"num\">" << p.tp << "</td><td class=\"num\">" << p.fp
        << "</td><td class=\"num\">" << p.fn << "</td></tr>\n";
    }
    s << "</table><p>" << t.scenes << " scenes, " << t.frames << " scored frames; objects: "
      << t.objects.matched << " of " << t.objects.truth << " believed, " << t.objects.ghosts
      << " ghosts, " << t.objects.duplicates << " duplicates, " << t.identity_switches
      << " identity switches.</p>\n";
  };
  table("accepted", "The scenes the protocol keeps", report.accepted);
  table("first-draw", "Each scene's first draw (nothing redrawn)", report.first_draw);
  s << "<h2>Scenes</h2><p>Reproduce one with <code>scenecheck eval relations --mix "
    << Escape(options.mix) << " --scenes " << options.scenes << " --seed " << options.seed
    << " --only N --out DIR</code>.</p><table id=\"scenes\"><tr><th>N</th><th>kind</th>"
       "<th>missing (true, not believed)</th><th>unexpected (believed, not true)</th></tr>\n";
  for (const RelationsScene& sc : report.scene_results) {
    const bool ok = sc.missing.empty() && sc.unexpected.empty();
    s << "<tr><td class=\"num\">" << sc.index << "</td><td>" << Escape(sc.kind) << "</td><td>"
      << (ok ? "<span class=\"pass\">all right</span>" : Joined(sc.missing)) << "</td><td>"
      << Joined(sc.unexpected) << "</td></tr>\n";
  }
  s << "</table></body></html>\n";
  WritePage(dir, s.str());
}

}  // namespace scenecheck::harness
