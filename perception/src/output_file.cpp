#include "scenecheck/perception/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <filesystem>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace scenecheck::perception {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void CannotWrite(const std::string& path, const std::string& why) {
  throw std::runtime_error(path + ": cannot write: " + why);
}

/// Where the bytes of an output go.
struct Target {
  fs::path file;         ///< what is opened or renamed over
  bool special = false;  ///< a device, pipe or socket: written in place
};

Target Resolve(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symlinks
  if (fs::is_directory(st)) CannotWrite(path, "it is a folder");
  if (fs::exists(st) && !fs::is_regular_file(st)) return {path, true};
  // A regular file or none yet: follow the links to the name the file has (or will
  // have), so that the rename replaces the file and keeps every link to it.
  // A name under /dev or /proc (/dev/stdout, /proc/self/fd/1) is a process's open file,
  // whatever it points at: replacing that file would cut it off from the process.
  auto is_process_file = [](const fs::path& q) {
    const std::string s = q.lexically_normal().string();
    return s.rfind("/dev/", 0) == 0 || s.rfind("/proc/", 0) == 0;
  };
  fs::path p = path;
  for (int hops = 0; hops < 40; ++hops) {
    if (is_process_file(fs::absolute(p, ec))) return {path, true};
    if (!fs::is_symlink(fs::symlink_status(p, ec))) break;
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) break;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  return {p, false};
}

void WriteBytes(const std::string& path, const fs::path& file, const std::string& bytes,
                std::ios::openmode mode) {
  std::ofstream out(file, std::ios::binary | mode);
  if (!out) CannotWrite(path, "cannot open it");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) CannotWrite(path, "write failed (disk full?)");
}

/// Appended, after what this process has written to its own streams: the target may be
/// this process's standard output.
void WriteInPlace(const std::string& path, const fs::path& file, const std::string& bytes) {
  std::cout.flush();
  std::fflush(stdout);
  WriteBytes(path, file, bytes, std::ios::app);
}

fs::path TempBeside(const fs::path& target) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  // The name keeps the target's extension: some writers choose the format by it.
  return dir / (".tmp-" + std::to_string(::getpid()) + "-" + target.filename().string());
}

}  // namespace

void CheckOutputFile(const std::string& path) {
  const Target t = Resolve(path);
  if (t.special) {
    if (::access(t.file.c_str(), W_OK) != 0) CannotWrite(path, "it is not writable");
    return;
  }
  std::error_code ec;
  const fs::path dir = t.file.has_parent_path() ? t.file.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    CannotWrite(path, "folder '" + dir.string() + "' does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    CannotWrite(path, "folder '" + dir.string() + "' is not writable");
  }
}

void WriteOutputFileVia(const std::string& path,
                        const std::function<void(const std::string& temp)>& write) {
  const Target t = Resolve(path);
  const fs::path temp =
      TempBeside(t.special ? fs::temp_directory_path() / t.file.filename() : t.file);
  std::error_code ec;
  try {
    write(temp.string());
    if (t.special) {
      std::ifstream in(temp, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      WriteInPlace(path, t.file, bytes);
      fs::remove(temp, ec);
    } else {
      fs::rename(temp, t.file, ec);
      if (ec) CannotWrite(path, ec.message());
    }
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
}

void WriteOwnedFile(const std::string& path, const void* data, std::size_t n) {
  const fs::path temp = TempBeside(path);
  auto fail = [&](const char* what) {
    const std::string reason = std::strerror(errno);
    ::unlink(temp.c_str());
    CannotWrite(path, std::string(what) + " (" + reason + ")");
  };
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) fail("cannot open it");
  const auto* p = static_cast<const char*>(data);
  for (std::size_t done = 0; done < n;) {
    const ssize_t k = ::write(fd, p + done, n - done);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      ::close(fd);
      fail("write failed (disk full?)");
    }
    done += static_cast<std::size_t>(k);
  }
  if (::close(fd) != 0) fail("write failed (disk full?)");
  if (::rename(temp.c_str(), path.c_str()) != 0) fail("cannot rename it into place");
}

void WriteOutputFile(const std::string& path, const std::string& bytes) {
  const Target t = Resolve(path);
  if (t.special) {
    WriteInPlace(path, t.file, bytes);
    return;
  }
  WriteOutputFileVia(path, [&](const std::string& temp) {
    WriteBytes(path, temp, bytes, std::ios::out | std::ios::trunc);
  });
}

}  // namespace scenecheck::perception
