#pragma once
// Output folders of the command line that are written whole or not at all.

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace scenecheck::cli {

/// An output folder written whole or not at all (`run --out`, `--report`): files go to a
/// staging folder beside DIR, which replaces DIR when the command completes and is
/// removed when it does not (bad input found mid-run). DIR may exist only as an earlier
/// output of the same kind (holding `marker`) or empty: anything else is refused before
/// the command runs.
class OutputFolder {
 public:
  OutputFolder(const std::string& dir, const std::string& marker) : final_(dir) {
    if (dir.empty()) return;
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(final_, ec)) {
      const bool earlier = fs::is_regular_file(final_ / marker, ec);
      if (!fs::is_directory(final_, ec) || (!earlier && !fs::is_empty(final_, ec))) {
        throw std::runtime_error(dir + ": exists and is not an earlier output folder (no " +
                                 marker + "): give a new or empty folder");
      }
    }
    const fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
    staging_ = parent / ("." + final_.filename().string() + ".partial-" +
                         std::to_string(::getpid()));
    fs::remove_all(staging_, ec);
  }
  ~OutputFolder() {
    std::error_code ec;
    if (!staging_.empty()) std::filesystem::remove_all(staging_, ec);
  }
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  std::string staging() const { return staging_.string(); }
  /// The staged folder becomes DIR.
  void Commit() {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::remove_all(final_, ec);
    fs::rename(staging_, final_, ec);
    if (ec) throw std::runtime_error(final_.string() + ": cannot write: " + ec.message());
    staging_.clear();
  }

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
};

}  // namespace scenecheck::cli
