#pragma once
// What the fuzz targets share. A target feeds one reader arbitrary bytes; the reader may
// refuse them, but only as the project refuses bad input: a std::exception whose message
// is one line naming the file (or the input) it came from. Anything else (a crash, a
// sanitizer report, another exception, a message of two lines or without the name) is a
// defect, and the target aborts so that the fuzzer keeps the input.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

namespace scenecheck::fuzz {

/// The input as a file the reader opens (in /dev/shm: memory, not disk).
inline std::string AsFile(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  const std::string path = "/dev/shm/scenecheck_fuzz_" + std::to_string(::getpid()) + ext;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

inline void CheckRefusal(const std::exception& e, const std::string& name) {
  const std::string what = e.what();
  if (what.rfind(name, 0) != 0 || what.find('\n') != std::string::npos) {
    std::fprintf(stderr, "refusal without the name '%s' or not on one line: %s\n",
                 name.c_str(), what.c_str());
    std::abort();
  }
}

/// Runs read(); a std::exception must be a proper refusal that names `name`.
template <typename F>
void Expect(const std::string& name, F&& read) {
  try {
    read();
  } catch (const std::exception& e) {
    CheckRefusal(e, name);
  }
}

}  // namespace scenecheck::fuzz
