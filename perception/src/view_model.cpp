#include "scenecheck/perception/view_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace scenecheck::perception {
namespace {

constexpr int kMaxStridePx = 64;
// A ray this close to parallel with a slab never crosses it.
constexpr double kParallelEpsilon = 1e-12;

// One solid as the rays see it: the box in the rays' terms, its inset, and its cells.
struct SolidRays {
  BoxRays box;
  Eigen::Vector3d inset_half;
  cv::Rect cells;  // the cells its silhouette may cover
};

// Depth (along the optical axis, since d_C.z = 1) where the ray o + t d enters the box
// |x| <= half; negative when it misses the box or starts inside it.
double Entry(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half) {
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < kParallelEpsilon) {
      if (std::abs(o[a]) > half[a]) return -1.0;
      continue;
    }
    const double inv = 1.0 / d[a];
    const double ta = (-half[a] - o[a]) * inv;
    const double tb = (half[a] - o[a]) * inv;
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  if (t0 > t1 || !(t0 > 0.0)) return -1.0;
  return t0;
}

// The cells of the grid (cols x rows) that the box's projection may cover: the bounding
// rectangle of its projected corners, or the whole grid when a corner lies at or behind
// the camera plane.
cv::Rect CellsOf(const OrientedBox& box, const Eigen::Isometry3d& X_CW, const CameraIntrinsics& K,
                 int stride, int cols, int rows) {
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0;
  double u1 = -u0, v1 = -u0;
  for (const Eigen::Vector3d& corner_W : box.Corners()) {
    const Eigen::Vector3d p_C = X_CW * corner_W;
    if (p_C.z() < 0.5 * K.min_range_m()) return {0, 0, cols, rows};
    const Eigen::Vector2d uv = K.Project(p_C);
    u0 = std::min(u0, uv.x());
    v0 = std::min(v0, uv.y());
    u1 = std::max(u1, uv.x());
    v1 = std::max(v1, uv.y());
  }
  // Cell c holds pixel c * stride + stride / 2; take every cell whose pixel may be inside.
  const auto first = [&](double p) {
    return static_cast<int>(std::clamp(std::floor(p / stride) - 1.0, 0.0, 1e6));
  };
  const int x0 = std::min(first(u0), cols), y0 = std::min(first(v0), rows);
  const int x1 = std::min(cols, first(u1) + 3), y1 = std::min(rows, first(v1) + 3);
  if (x1 <= x0 || y1 <= y0) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

SolidRays RaysOf(const OrientedBox& box, const Eigen::Isometry3d& X_WC,
                 const Eigen::Isometry3d& X_CW, const CameraIntrinsics& K, const ViewModelParams& p,
                 int cols, int rows) {
  SolidRays r;
  r.box = BoxRays(box, X_WC);
  const Eigen::Vector3d& half = r.box.half;
  for (int a = 0; a < 3; ++a) r.inset_half[a] = half[a] - std::min(p.inset_m, 0.25 * half[a]);
  r.cells = CellsOf(box, X_CW, K, p.stride_px, cols, rows);
  return r;
}

// The pixel a cell's ray passes through.
int CellPixel(int cell, int stride, int size) {
  return std::min(cell * stride + stride / 2, size - 1);
}

// The z-buffer of two layers: the nearest and the second nearest solid at each cell.
void DrawNearest(const std::vector<SolidRays>& rays, const CameraIntrinsics& K, int stride,
                 ViewComparison* out) {
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const SolidRays& r = rays[i];
    for (int y = r.cells.y; y < r.cells.y + r.cells.height; ++y) {
      float* depth = out->depth.ptr<float>(y);
      int* label = out->label.ptr<int>(y);
      float* depth2 = out->depth2.ptr<float>(y);
      int* label2 = out->label2.ptr<int>(y);
      const double v = CellPixel(y, stride, K.height());
      for (int x = r.cells.x; x < r.cells.x + r.cells.width; ++x) {
        const Eigen::Vector3d d_C = K.Backproject(CellPixel(x, stride, K.width()), v, 1.0);
        const float t = static_cast<float>(Entry(r.box.o_B, r.box.R_BC * d_C, r.box.half));
        if (t < 0.0f) continue;
        if (label[x] < 0 || t < depth[x]) {
          depth2[x] = depth[x];
          label2[x] = label[x];
          depth[x] = t;
          label[x] = static_cast<int>(i);
        } else if (label2[x] < 0 || t < depth2[x]) {
          depth2[x] = t;
          label2[x] = static_cast<int>(i);
        }
      }
    }
  }
}

// Index of the largest vote, -1 when every vote is 0.
int MostVoted(const std::vector<int>& votes) {
  const auto most = std::max_element(votes.begin(), votes.end());
  return most != votes.end() && *most > 0 ? static_cast<int>(most - votes.begin()) : -1;
}

// Solid i against the observed depth, through its inset silhouette. votes, shares: one
// counter per solid, zero on entry.
SolidView CompareSolid(int i, const SolidRays& r, const CameraIntrinsics& K,
                       const cv::Mat& observed_depth, const ViewComparison& model,
                       const ViewModelParams& p, std::vector<int>* votes,
                       std::vector<int>* shares) {
  const double margin = p.margin_m;
  const double share_margin = p.share_margin_m;
  SolidView s;
  const int stride = model.stride_px;
  for (int y = r.cells.y; y < r.cells.y + r.cells.height; ++y) {
    const int pv = CellPixel(y, stride, K.height());
    const float* depth = model.depth.ptr<float>(y);
    const int* label = model.label.ptr<int>(y);
    const float* depth2 = model.depth2.ptr<float>(y);
    const int* label2 = model.label2.ptr<int>(y);
    for (int x = r.cells.x; x < r.cells.x + r.cells.width; ++x) {
      const int pu = CellPixel(x, stride, K.width());
      const Eigen::Vector3d d_B = r.box.R_BC * K.Backproject(pu, pv, 1.0);
      if (Entry(r.box.o_B, d_B, r.inset_half) < 0.0) continue;
      const double t = Entry(r.box.o_B, d_B, r.box.half);
      if (t < K.min_range_m() || t > K.max_range_m()) continue;
      ++s.cells;
      const float z = observed_depth.empty() ? 0.0f : observed_depth.at<float>(pv, pu);
      if (!(z > 0.0f) || !std::isfinite(z)) {
        ++s.no_reading;
      } else if (z < t - margin) {
        ++s.hidden;
        const int j = label[x];
        if (j >= 0 && j != i && std::abs(z - depth[x]) <= margin) {
          ++s.hidden_by_model;
          ++(*votes)[j];
        }
      } else if (z > t + margin) {
        ++s.through;
      } else {
        ++s.seen;
        // The other of the two nearest solids, when its surface agrees too.
        const int j = label[x] != i ? label[x] : label2[x];
        const float zj = label[x] != i ? depth[x] : depth2[x];
        // j explains the reading as well as this solid does, or better.
        if (j >= 0 && std::abs(z - zj) <= margin &&
            std::abs(z - zj) <= std::abs(z - t) + share_margin) {
          ++s.shared;
          ++(*shares)[j];
        }
      }
    }
  }
  s.occluder = MostVoted(*votes);
  s.sharer = MostVoted(*shares);
  return s;
}

}  // namespace

void ViewModelParams::Validate() const {
  if (stride_px < 1 || stride_px > kMaxStridePx) {
    throw std::invalid_argument("ViewModelParams.stride_px must be in [1, " +
                                std::to_string(kMaxStridePx) + "], got " +
                                std::to_string(stride_px));
  }
  if (!(margin_m >= 0.0) || !std::isfinite(margin_m)) {
    throw std::invalid_argument("ViewModelParams.margin_m must be a finite number >= 0");
  }
  if (!(share_margin_m >= 0.0) || !std::isfinite(share_margin_m)) {
    throw std::invalid_argument("ViewModelParams.share_margin_m must be a finite number >= 0");
  }
  if (!(inset_m >= 0.0) || !std::isfinite(inset_m)) {
    throw std::invalid_argument("ViewModelParams.inset_m must be a finite number >= 0");
  }
}

ViewModel::ViewModel(ViewModelParams params) : params_(params) { params_.Validate(); }

BoxRays::BoxRays(const OrientedBox& box, const Eigen::Isometry3d& X_WC) {
  const Eigen::Matrix3d R_WB =
      Eigen::AngleAxisd(box.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  R_BC = R_WB.transpose() * X_WC.linear();
  o_B = R_WB.transpose() * (X_WC.translation() - box.center_W);
  half = 0.5 * box.size_m.cwiseMax(0.0);
}

double BoxRays::EntryDepth(const CameraIntrinsics& K, double u, double v) const {
  return Entry(o_B, R_BC * K.Backproject(u, v, 1.0), half);
}

const ViewComparison& ViewModel::Compare(const std::vector<OrientedBox>& solids,
                                         const CameraIntrinsics& K, const Eigen::Isometry3d& X_WC,
                                         const cv::Mat& observed_depth) {
  if (!observed_depth.empty() &&
      (observed_depth.type() != CV_32FC1 || observed_depth.cols != K.width() ||
       observed_depth.rows != K.height())) {
    throw std::invalid_argument("ViewModel::Compare: the observed depth must be CV_32FC1 of " +
                                std::to_string(K.width()) + "x" + std::to_string(K.height()));
  }
  const int stride = params_.stride_px;
  const int cols = (K.width() + stride - 1) / stride;
  const int rows = (K.height() + stride - 1) / stride;
  out_.stride_px = stride;
  out_.depth.create(rows, cols, CV_32FC1);
  out_.depth.setTo(0.0f);
  out_.label.create(rows, cols, CV_32SC1);
  out_.label.setTo(-1);
  out_.depth2.create(rows, cols, CV_32FC1);
  out_.depth2.setTo(0.0f);
  out_.label2.create(rows, cols, CV_32SC1);
  out_.label2.setTo(-1);
  out_.solids.assign(solids.size(), SolidView{});
  const Eigen::Isometry3d X_CW = X_WC.inverse();

  std::vector<SolidRays> rays;
  rays.reserve(solids.size());
  for (const OrientedBox& box : solids)
    rays.push_back(RaysOf(box, X_WC, X_CW, K, params_, cols, rows));

  DrawNearest(rays, K, stride, &out_);
  for (std::size_t i = 0; i < solids.size(); ++i) {
    occluder_votes_.assign(solids.size(), 0);
    sharer_votes_.assign(solids.size(), 0);
    out_.solids[i] = CompareSolid(static_cast<int>(i), rays[i], K, observed_depth, out_, params_,
                                  &occluder_votes_, &sharer_votes_);
  }
  return out_;
}

}  // namespace scenecheck::perception
