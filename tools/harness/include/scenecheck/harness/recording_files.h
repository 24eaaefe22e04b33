#pragma once
// The files of a recording in the BOP layout, read and checked before any frame is
// interpreted: scene_camera.json (per-frame intrinsics and pose), scene_facts.json (the
// truth a generated recording carries) and the frame images. Every reader throws
// std::runtime_error "<file>: <what was expected>", one line, for whatever the file
// holds: malformed JSON, a wrong type, a non-finite number, an impossible camera.

#include <array>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "scenecheck/sim/world.h"

namespace scenecheck::harness {

/// One frame's camera of scene_camera.json.
struct BopCamera {
  std::array<double, 9> K{};      ///< cam_K, row-major; fx, fy > 0
  bool has_pose = false;          ///< cam_R_w2c and cam_t_w2c given
  std::array<double, 9> R_w2c{};  ///< a rotation (orthonormal, determinant +1)
  std::array<double, 3> t_w2c_mm{};
  double depth_scale = 1.0;  ///< mm per depth unit, > 0
};

/// scene_camera.json: frame id (0-999999) -> camera.
std::map<int, BopCamera> ParseBopCameras(const std::string& json_text, const std::string& path);
std::map<int, BopCamera> ReadBopCameras(const std::string& path);

/// Throws "<where>: 'cam_K' must have its principal point inside the W x H image".
void CheckCameraFitsImage(const BopCamera& camera, const cv::Size& image,
                          const std::string& where);

/// scene_facts.json of a generated recording.
struct SceneFactsFile {
  std::vector<sim::ObjectState> objects;             ///< the true objects
  std::vector<std::string> facts;                    ///< true facts of every frame ...
  std::map<int, std::vector<std::string>> frame_facts;  ///< ... unless the frame has its own
  const std::vector<std::string>& FactsOf(int frame) const;
};
SceneFactsFile ParseSceneFacts(const std::string& json_text, const std::string& path);
SceneFactsFile ReadSceneFacts(const std::string& path);

/// A PNG, JPEG or TIFF image file decoded by OpenCV (cv::IMREAD_* flags), at most 64
/// Mpx, with what its decoder would
/// print on stderr folded into the one error line. Throws "<path>: cannot read <what>
/// (<decoder's reason>)" when the file is missing or does not decode.
cv::Mat ReadImageFile(const std::string& path, int flags, const std::string& what);
/// The same from bytes in memory; `path` is only used in messages.
cv::Mat DecodeImage(const std::string& bytes, int flags, const std::string& path,
                    const std::string& what);

}  // namespace scenecheck::harness
