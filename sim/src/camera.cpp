#include "scenecheck/sim/camera.h"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace scenecheck::sim {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}  // namespace

SensorModel SensorPreset(const std::string& name) {
  if (name == "xtion") {
    return {name,
            perception::CameraIntrinsics::FromFieldOfView(640, 480, 58.0 * kDegToRad,
                                                          45.0 * kDegToRad, 0.8, 3.5),
            30.0};
  }
  if (name == "ideal") {
    return {name,
            perception::CameraIntrinsics::FromFieldOfView(640, 480, 58.0 * kDegToRad,
                                                          45.0 * kDegToRad, 0.05, 10.0),
            30.0};
  }
  throw std::invalid_argument("unknown camera preset '" + name + "' (expected xtion or ideal)");
}

perception::RgbdFrame CapturedFrame::Frame(const perception::CameraIntrinsics& K) const {
  return perception::RgbdFrame(images.bgr, images.depth, K, X_WC, stamp_s, index);
}

RgbdCamera::RgbdCamera(SensorModel model, std::unique_ptr<Renderer> renderer)
    : model_(std::move(model)), renderer_(std::move(renderer)) {
  if (!renderer_) throw std::invalid_argument("RgbdCamera: no renderer");
}

RgbdCamera::~RgbdCamera() = default;

void RgbdCamera::Capture(const World& world, int index, CapturedFrame* out) {
  items_.clear();
  for (const Visual& v : world.Visuals()) {
    auto it = mesh_ids_.find(v.mesh);
    if (it == mesh_ids_.end()) it = mesh_ids_.emplace(v.mesh, renderer_->AddMesh(*v.mesh)).first;
    RenderItem item;
    item.mesh = it->second;
    item.X_WO = v.X_WO;
    item.scale = v.scale;
    item.colour = v.colour;
    item.instance = v.instance;
    items_.push_back(item);
  }
  out->X_WC = world.X_WC();
  out->index = index;
  out->stamp_s = world.time_s();
  renderer_->Render(items_, model_.K, out->X_WC, light_, &out->images);
  // The sensor sees nothing outside its range: no reading there.
  cv::Mat& depth = out->images.depth;
  const float lo = static_cast<float>(model_.K.min_range_m());
  const float hi = static_cast<float>(model_.K.max_range_m());
  for (int r = 0; r < depth.rows; ++r) {
    float* row = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) {
      if (row[c] < lo || row[c] > hi) row[c] = 0.0f;
    }
  }
  out->objects = world.Objects();
  out->facts = world.TrueFacts();
}

}  // namespace scenecheck::sim
