#pragma once
// Writing output files so that no reader ever sees half of one: every module's writer
// (PLY meshes, the recognition model, JSON, PNG frames, datasets) goes through here.
//
// A regular file (or a name not yet taken) is written beside its target under a
// temporary name and renamed over it. A symlink is followed and the file it names is
// replaced the same way, so the link stays a link. A target that is not a regular file
// (a terminal, a pipe), or a name under /dev or /proc (/dev/stdout, /proc/self/fd/N: a
// process's open file, even when that is a regular file) is written in place, once the
// whole content is ready.

#include <cstddef>
#include <functional>
#include <string>

namespace scenecheck::perception {

/// Throws std::runtime_error "<path>: cannot write: <why>" when WriteOutputFile could not
/// write there (a missing or unwritable folder, a folder as the target). Creates nothing:
/// commands call it before they start, so a bad path fails before any work.
void CheckOutputFile(const std::string& path);

/// Writes bytes to path as above. Throws std::runtime_error "<path>: cannot write: <why>".
void WriteOutputFile(const std::string& path, const std::string& bytes);

/// Writes data[0..n) to a regular file in a folder the caller owns and made (a dataset's
/// frames): beside it under the same temporary name, then renamed over it, with neither
/// links followed nor devices told apart. Four system calls; the hot path of `gen`, which
/// writes a dozen files a frame. Throws std::runtime_error "<path>: cannot write: <why>".
void WriteOwnedFile(const std::string& path, const void* data, std::size_t n);

/// For writers that need a file name of their own (cv::FileStorage, encoders): calls
/// write(temp) with a temporary path beside the target, then puts that file in place as
/// WriteOutputFile does. The temporary file is removed whatever happens.
void WriteOutputFileVia(const std::string& path,
                        const std::function<void(const std::string& temp)>& write);

}  // namespace scenecheck::perception
