#include "scenecheck/sim/camera.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "scenecheck/sim/random.h"

namespace scenecheck::sim {
namespace {

/// Planck's law up to the factors that cancel in a ratio at one wavelength:
/// 1 / (exp(c2 / (lambda T)) - 1), c2 = h c / k_B.
double PlanckShape(double wavelength_m, double kelvin) {
  constexpr double kC2 = 1.438776877e-2;  // m K
  return 1.0 / std::expm1(kC2 / (wavelength_m * kelvin));
}

}  // namespace

Eigen::Vector3d ColourTemperatureRgb(double kelvin) {
  if (!(kelvin >= 1000.0 && kelvin <= 40000.0)) {
    throw std::invalid_argument("colour temperature " + std::to_string(kelvin) +
                                " K: expected 1000-40000 K");
  }
  const double wavelengths_m[3] = {610e-9, 550e-9, 465e-9};
  Eigen::Vector3d rgb;
  for (int c = 0; c < 3; ++c) {
    rgb[c] = PlanckShape(wavelengths_m[c], kelvin) / PlanckShape(wavelengths_m[c], 6500.0);
  }
  const double luminance = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
  return rgb / luminance;
}

Light ToRendererLight(const LightDesc& d) {
  Light light;
  light.direction_W = d.direction_W;
  light.intensity = d.intensity;
  light.ambient = d.ambient;
  light.colour_rgb = ColourTemperatureRgb(d.temperature_k);
  return light;
}

perception::RgbdFrame CapturedFrame::Frame(const perception::CameraIntrinsics& K) const {
  return perception::RgbdFrame(images.bgr, images.depth, K, X_WC, stamp_s, index);
}

namespace {

const SensorModel& Checked(const SensorModel& model) {
  model.Validate();
  return model;
}

/// A 64-bit fingerprint of a mesh's content (positions, normals, colours, triangles).
std::uint64_t Fingerprint(const TriangleMesh& m) {
  std::uint64_t h = Mix64(m.positions.size() ^ (m.triangles.size() << 32));
  auto add = [&h](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= bytes; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + i, 8);
      h = Mix64(h ^ w);
    }
    std::uint64_t tail = 0;
    if (bytes > i) std::memcpy(&tail, p + i, bytes - i);  // never from a null (empty) array
    h = Mix64(h ^ tail ^ (static_cast<std::uint64_t>(bytes) << 56));
  };
  add(m.positions.data(), m.positions.size() * sizeof(m.positions[0]));
  add(m.normals.data(), m.normals.size() * sizeof(m.normals[0]));
  add(m.colours.data(), m.colours.size() * sizeof(m.colours[0]));
  add(m.triangles.data(), m.triangles.size() * sizeof(m.triangles[0]));
  add(m.uvs.data(), m.uvs.size() * sizeof(m.uvs[0]));
  return h;
}

/// Same objects in the same state, bit for bit.
bool SameState(const std::vector<ObjectState>& a, const std::vector<ObjectState>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].held != b[i].held || a[i].X_WO.matrix() != b[i].X_WO.matrix()) {
      return false;
    }
  }
  return true;
}

}  // namespace

RgbdSensor::RgbdSensor(const SensorModel& model)
    : depth_(Checked(model).K, model.depth), colour_(model.colour) {}

void RgbdSensor::Apply(CapturedFrame* f) {
  if (f->sensed) throw std::logic_error("RgbdSensor: the frame was already sensed");
  // The renderer wrote the exact depth into images.depth: keep it as truth and give the
  // sensor's reading the other buffer (the two alternate, so nothing is reallocated).
  cv::swap(f->images.depth, f->exact_depth);
  if (f->images.depth.data == f->exact_depth.data) f->images.depth.release();
  depth_.Apply(f->exact_depth, SeedFor(f->scene_seed, f->index, RandomPurpose::kDepthNoise),
               &f->images.depth);
  colour_.Apply(SeedFor(f->scene_seed, f->index, RandomPurpose::kColourNoise), &f->images.bgr);
  CountValidPixels(f->images.instance, f->images.depth, &f->visibility);
  f->sensed = true;
}

RgbdCamera::RgbdCamera(SensorModel model, std::unique_ptr<Renderer> renderer)
    : model_(std::move(model)),
      renderer_(std::move(renderer)),
      light_(ToRendererLight(LightDesc{})),
      sensor_(model_) {
  if (!renderer_) throw std::invalid_argument("RgbdCamera: no renderer");
}

RgbdCamera::~RgbdCamera() = default;

void RgbdCamera::Capture(const World& world, int index, CapturedFrame* out) {
  Capture(world, world.X_WC(), index, out);
}

void RgbdCamera::Capture(const World& world, const Eigen::Isometry3d& X_WC, int index,
                         CapturedFrame* out) {
  Render(world, X_WC, index, out);
  sensor_.Apply(out);
}

void RgbdCamera::Render(const World& world, const Eigen::Isometry3d& X_WC, int index,
                        CapturedFrame* out) {
  const std::vector<Visual> visuals = world.Visuals();
  items_.clear();
  ++captures_;
  for (const Visual& v : visuals) {
    const std::uint64_t key = Fingerprint(*v.mesh);
    auto it = mesh_ids_.find(key);
    if (it == mesh_ids_.end()) {
      // The camera uploads textures itself (TextureId), so that it can free them.
      TriangleMesh shape = *v.mesh;
      shape.texture.reset();
      it = mesh_ids_.emplace(key, renderer_->AddMesh(shape)).first;
    }
    RenderItem item;
    item.mesh = it->second;
    item.X_WO = v.X_WO;
    item.scale = v.scale;
    item.colour = v.colour;
    const Texture* texture = v.texture ? v.texture.get() : v.mesh->texture.get();
    if (texture != nullptr) item.texture = TextureId(*texture);
    item.gloss = v.gloss;
    item.instance = v.instance;
    items_.push_back(item);
  }
  ReleaseUnusedTextures();
  out->X_WC = X_WC;
  out->K = model_.K;
  out->index = index;
  out->scene_seed = world.scene().seed;
  out->stamp_s = world.time_s();
  renderer_->Render(items_, model_.K, X_WC, light_, &out->images);
  out->sensed = false;

  out->objects = world.Objects();
  if (facts_world_ != &world || !SameState(out->objects, facts_objects_)) {
    facts_ = world.TrueFacts();
    facts_world_ = &world;
    facts_objects_ = out->objects;
  }
  out->facts = facts_;
  out->visibility =
      ComputeVisibility(visuals, out->objects, model_.K, X_WC, out->images.instance, &rasterizer_);
}

int RgbdCamera::TextureId(const Texture& texture) {
  auto t = textures_.find(texture.hash);
  if (t == textures_.end()) {
    t = textures_.emplace(texture.hash, UploadedTexture{renderer_->AddTexture(texture), 0}).first;
  }
  t->second.last_capture = captures_;
  return t->second.id;
}

void RgbdCamera::ReleaseUnusedTextures() {
  // Scenes come and go (an eval draws hundreds, each with its own prints and surfaces):
  // past a few dozen, the textures the current capture does not draw are freed.
  constexpr std::size_t kKeep = 32;
  if (textures_.size() <= kKeep) return;
  for (auto t = textures_.begin(); t != textures_.end();) {
    if (t->second.last_capture != captures_) {
      renderer_->ReleaseTexture(t->second.id);
      t = textures_.erase(t);
    } else {
      ++t;
    }
  }
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& target_W) {
  const Eigen::Vector3d z = (target_W - eye_W).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << x, y, z;
  X_WC.translation() = eye_W;
  return X_WC;
}

}  // namespace scenecheck::sim
