#pragma once
// Organised point clouds in PCL's PCD format (v0.7): what an RGB-D recording made with
// PCL holds. The reader is the project's own, not pcl::io: Debian's libpcl_io links VTK,
// whose GL libraries must not meet OSMesa in one executable (docs/architecture.md).
//
// Supported: DATA ascii, binary and binary_compressed (LZF); fields x, y, z (F 4) and
// rgb or rgba (packed 0x00RRGGBB in 4 bytes, F or U), an optional label (U or I, 4
// bytes); other fields are skipped. Points whose z is NaN, infinite or <= 0 have no
// reading.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "scenecheck/perception/rgbd_frame.h"

namespace scenecheck::harness {

/// One organised cloud: width x height points, row-major, in the camera's optical frame.
struct PcdCloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> xyz;              ///< metres; NaN where there is no reading
  std::vector<std::array<std::uint8_t, 3>> rgb;  ///< R, G, B; black when there is no colour
  std::vector<std::uint32_t> label;              ///< empty when the file has no label field
  bool has_colour = false;
  int valid = 0;  ///< points with a reading
};

/// The PCD files of a path: itself when it is a file, else the folder's *.pcd sorted by
/// the number in their names (learn2 before learn10). Throws std::runtime_error naming
/// the path when it does not exist or holds no .pcd file.
std::vector<std::string> PcdFilesIn(const std::string& path);

/// Reads a PCD file. Throws std::runtime_error "<path>: <what was expected>" when it is
/// missing, malformed, truncated, unorganised (height 1: there is no image to make), or
/// lacks x, y or z.
PcdCloud ReadPcd(const std::string& path);

/// Writes an organised cloud as PCD (DATA binary; fields x y z rgb, and label when the
/// cloud has labels). For tests and for converting recordings. Throws std::runtime_error
/// naming the file when it cannot be written.
void WritePcd(const std::string& path, const PcdCloud& cloud);

/// The pinhole intrinsics an organised cloud was made with, fitted to its points
/// (u = fx x / z + cx, v = fy y / z + cy, least squares). Throws std::runtime_error naming
/// `where` when fewer than 100 points have readings or the fit is degenerate.
perception::CameraIntrinsics IntrinsicsOf(const PcdCloud& cloud, double min_range_m,
                                          double max_range_m, const std::string& where);

/// The cloud as an RGB-D frame (depth = z) with the given intrinsics and camera pose.
perception::RgbdFrame FrameOf(const PcdCloud& cloud, const perception::CameraIntrinsics& K,
                              const Eigen::Isometry3d& X_WC, double stamp_s, int index);

}  // namespace scenecheck::harness
