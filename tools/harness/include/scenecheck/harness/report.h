#pragma once
// Machine-readable and human-readable reports of a run (keys as the README documents them).

#include <opencv2/core.hpp>
#include <ostream>
#include <string>

#include "scenecheck/harness/scenario.h"

namespace scenecheck::harness {

/// The `run --json` document (the README's keys; extra keys may be added, never renamed).
std::string RunResultToJson(const RunResult& result);


/// One trace line for a frame.
void PrintFrame(std::ostream& os, const FrameRecord& f);

}  // namespace scenecheck::harness

namespace scenecheck::harness {

/// The colour image with every KB object's box drawn (green: matched to a true
/// object, red: unmatched) and its name, plus true objects' centres as white crosses.
cv::Mat DrawOverlay(const FrameRecord& record, const sim::CapturedFrame& capture,
                    const perception::CameraIntrinsics& K);

/// A recording's frame (no truth): every KB object's box in yellow with its name and
/// confidence, and what perception turned down.
cv::Mat DrawRecordingOverlay(const FrameRecord& record, const cv::Mat& bgr,
                             const Eigen::Isometry3d& X_WC, const perception::CameraIntrinsics& K);

/// The KB's objects seen from above: footprints (x of W up the image, 2.5 mm a pixel,
/// centred on the objects), each with its name and the height of its top, on a 10 cm
/// grid; the camera as a triangle when in view.
cv::Mat DrawTopDownMap(const FrameRecord& record, const Eigen::Isometry3d& X_WC);

/// Writes DIR/rgb/NNNNNN.png, DIR/depth/NNNNNN.png (uint16 mm), DIR/instance/NNNNNN.png
/// (uint16 instance ids) and DIR/overlay/NNNNNN.png for one frame, each atomically.
/// The folders must exist (see PrepareOutputDir).
void WriteFrameImages(const std::string& dir, const FrameRecord& record,
                      const sim::CapturedFrame& capture, const perception::CameraIntrinsics& K);

/// Creates DIR and its image folders; throws std::runtime_error naming DIR when it
/// cannot (a file in the way, no permission).
void PrepareOutputDir(const std::string& dir);

/// Writes an image as PNG, atomically (temporary name, then rename). Throws
/// std::runtime_error naming the file when it cannot be encoded or written.
void WritePng(const std::string& path, const cv::Mat& image);

/// Prepares DIR (PrepareOutputDir) and sets run->on_capture to write every frame's
/// images there (WriteFrameImages). The callback keeps its own copy of DIR.
void RecordFramesTo(const std::string& dir, RunOptions* run);

}  // namespace scenecheck::harness
