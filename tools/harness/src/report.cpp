#include "scenecheck/harness/report.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <stdexcept>


namespace scenecheck::harness {
namespace {

using nlohmann::json;

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json Optional(const std::optional<std::string>& s) { return s ? json(*s) : json(nullptr); }

// One frame of the report: beliefs, truth, what perception made of it and the light.
json FrameJson(const FrameRecord& f) {
  json objects = json::array();
  for (const ObjectRecord& o : f.objects) {
    objects.push_back({{"id", o.id},
                       {"kb_id", o.kb_id},
                       {"type", Optional(o.type)},
                       {"colour", Optional(o.colour)},
                       {"confidence", o.confidence},
                       {"xyz", Vec(o.xyz_m)},
                       {"size", Vec(o.size_m)},
                       {"yaw", o.yaw_rad}});
  }
  json truth_objects = json::array();
  for (const TruthRecord& t : f.truth_objects) {
    truth_objects.push_back(
        {{"id", t.id},
         {"type", t.type},
         {"xyz", Vec(t.xyz_m)},
         {"size", Vec(t.size_m)},
         {"yaw", t.yaw_rad},
         {"held", t.held},
         {"visible", t.visible_fraction >= 0.0 ? json(t.visible_fraction) : json(nullptr)},
         {"visible_depth", t.depth_fraction >= 0.0 ? json(t.depth_fraction) : json(nullptr)}});
  }
  json detections = json::array();
  for (const DetectionRecord& d : f.detections) {
    detections.push_back({{"source", d.source},
                          {"type", Optional(d.type)},
                          {"colour", Optional(d.colour)},
                          {"similarity", d.similarity},
                          {"xyz", Vec(d.xyz_m)},
                          {"size", Vec(d.size_m)},
                          {"yaw", d.yaw_rad},
                          {"points", d.points},
                          {"roi", d.roi_px},
                          {"segment", d.segment},
                          {"match", d.match}});
  }
  json rejections = json::array();
  for (const RejectionRecord& x : f.rejections) {
    rejections.push_back({{"stage", x.stage},
                          {"reason", x.reason},
                          {"type", Optional(x.type)},
                          {"score", x.score},
                          {"roi", x.roi_px},
                          {"segment", x.segment}});
  }
  return {{"step", f.step},
          {"frame", f.frame},
          {"t", f.t_s},
          {"believed", f.believed},
          {"truth", f.truth},
          {"missing", f.missing},
          {"unexpected", f.unexpected},
          {"agreement", f.agreement},
          {"objects", objects},
          {"truth_objects", truth_objects},
          {"detections", detections},
          {"rejections", rejections},
          {"light", f.light_rgb ? Vec(*f.light_rgb) : json(nullptr)}};
}

}  // namespace

std::string RunResultToJson(const RunResult& r) {
  json doc;
  doc["scene"] = r.scene;
  doc["ok"] = r.ok;
  json frames = json::array();
  for (const FrameRecord& f : r.frames) frames.push_back(FrameJson(f));
  doc["frames"] = frames;
  json expects = json::array();
  for (const ExpectRecord& e : r.expects) {
    expects.push_back({{"index", e.index},
                       {"line", e.line},
                       {"after", e.after_step},
                       {"ok", e.ok},
                       {"missing", e.missing},
                       {"unexpected", e.unexpected},
                       {"not_failed", e.not_failed}});
  }
  doc["expects"] = expects;
  json failures = json::array();
  for (const FailureRecord& f : r.failures) {
    failures.push_back({{"step", f.step},
                        {"kind", f.kind},
                        {"detail", f.detail},
                        {"expected", f.expected},
                        {"context", f.context}});
  }
  doc["failures"] = failures;
  doc["pddl"] = r.pddl;
  doc["timing_ms_per_frame"] = {{"physics", r.timing.physics_ms},
                                {"render", r.timing.render_ms},
                                {"segment", r.timing.segment_ms},
                                {"recognise", r.timing.recognise_ms},
                                {"kb", r.timing.kb_ms},
                                {"stack", r.timing.stack_ms},
                                {"stack_median", r.timing.stack_median_ms},
                                {"protocol", r.timing.protocol_ms},
                                {"frames", r.timing.frames}};
  return doc.dump(1) + "\n";
}

void PrintFrame(std::ostream& os, const FrameRecord& f) {
  os << "  f" << std::setw(4) << std::setfill('0') << f.frame << std::setfill(' ')
     << "  t=" << std::fixed << std::setprecision(2) << f.t_s << "s  kb:";
  for (const ObjectRecord& o : f.objects) {
    os << ' ' << o.id << '[' << (o.type ? *o.type : "?") << ' ' << std::setprecision(2)
       << o.confidence << ']';
  }
  if (!f.truth.empty()) os << "  agree " << std::setprecision(0) << 100.0 * f.agreement << "%";
  if (!f.missing.empty()) {
    os << "  missing:";
    for (const auto& m : f.missing) os << ' ' << m;
  }
  if (!f.unexpected.empty()) {
    os << "  unexpected:";
    for (const auto& m : f.unexpected) os << ' ' << m;
  }
  os << '\n';
}

}  // namespace scenecheck::harness
