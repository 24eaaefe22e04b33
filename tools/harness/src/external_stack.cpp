// A stack that is another program: docs/stack-protocol.md. The harness starts it with
// /bin/sh -c, talks line-delimited JSON with it over its stdin and stdout (one socket,
// so that a write to a stack that died fails with an error rather than a signal), and
// passes each frame as two PNG files in a folder it owns.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "scenecheck/gen/png.h"
#include "scenecheck/harness/stack.h"
#include "stack_protocol.h"

extern char** environ;

namespace scenecheck::harness {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// A longest answer line: a belief of thousands of objects is far below it.
constexpr std::size_t kMaxLineBytes = 64u << 20;

/// The program, its end of the socket, and its exit.
class ChildProcess {
 public:
  explicit ChildProcess(const std::string& command) {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
      throw std::runtime_error(std::string("cannot create the stack's socket: ") +
                               std::strerror(errno));
    }
    fd_ = fds[0];
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 0);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);  // its own group: killed whole
    posix_spawnattr_setpgroup(&attr, 0);
    const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
    const int rc = ::posix_spawn(&pid_, "/bin/sh", &actions, &attr, const_cast<char**>(argv),
                                 environ);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    ::close(fds[1]);
    if (rc != 0) {
      ::close(fd_);
      throw std::runtime_error(std::string("cannot start /bin/sh: ") + std::strerror(rc));
    }
  }
  ~ChildProcess() { Stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// false when the program no longer reads (it exited).
  bool WriteLine(const std::string& line) {
    std::string data = line + '\n';
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t n = ::send(fd_, data.data() + done, data.size() - done, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }

  enum class Read { kLine, kClosed, kTimeout, kTooLong };
  Read ReadLine(double timeout_s, std::string* line) {
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(timeout_s));
    while (true) {
      if (const std::size_t nl = buffer_.find('\n'); nl != std::string::npos) {
        *line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return Read::kLine;
      }
      if (buffer_.size() > kMaxLineBytes) return Read::kTooLong;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline -
                                                                              Clock::now());
      if (left.count() <= 0) return Read::kTimeout;
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1 << 30)));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) continue;  // the deadline check above ends the wait
      char chunk[1 << 16];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return Read::kClosed;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  /// How the program ended ("exited with status 3", "was killed by signal 11"), waiting
  /// up to wait_s for it; empty while it still runs.
  std::string Ended(double wait_s) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(wait_s));
    while (pid_ > 0) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        if (WIFEXITED(status)) {
          ended_ = "exited with status " + std::to_string(WEXITSTATUS(status));
        } else if (WIFSIGNALED(status)) {
          ended_ = "was killed by signal " + std::to_string(WTERMSIG(status));
        } else {
          ended_ = "ended";
        }
        break;
      }
      if (r < 0 || Clock::now() >= deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return ended_;
  }

  /// Closes the socket, gives the program a moment to exit, then kills its group.
  void Stop(double grace_s = 2.0) {
    if (fd_ >= 0) {
      ::shutdown(fd_, SHUT_RDWR);
      ::close(fd_);
      fd_ = -1;
    }
    if (pid_ > 0 && Ended(grace_s).empty()) {
      ::kill(-pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
    }
  }

  /// Kills the program's group now (it hangs).
  void Kill() {
    if (pid_ > 0) ::kill(-pid_, SIGKILL);
    Stop(5.0);
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buffer_;
  std::string ended_;
};

/// The folder the frames are passed in: created for the run, removed after it.
class FramesFolder {
 public:
  FramesFolder() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "scenecheck-stack-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error(pattern + ": cannot create the stack's frames folder: " +
                               std::strerror(errno));
    }
    path_ = pattern;
  }
  ~FramesFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  FramesFolder(const FramesFolder&) = delete;
  FramesFolder& operator=(const FramesFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

class ExternalStack : public Stack {
 public:
  ExternalStack(const ExternalStackOptions& options, const StackContext& context)
      : options_(options), child_(options.command) {
    json hello = {{"type", "hello"},
                  {"protocol", kStackProtocolVersion},
                  {"scene", context.scene},
                  {"frames_dir", frames_.path().string()},
                  {"settings", context.settings}};
    Send(hello, "hello");
    const json answer = Receive(options_.start_timeout_s, "hello");
    CheckHello(answer);
  }

  ~ExternalStack() override {
    child_.WriteLine(json{{"type", "bye"}}.dump());
    child_.Stop();
  }

  void Update(const perception::RgbdFrame& frame, const kb::GripperState& gripper) override {
    const auto t0 = Clock::now();
    where_ = "frame " + std::to_string(frame.index());
    const std::string stem = (frames_.path() / FrameStem(frame.index())).string();
    WriteFramePngs(frame, stem);
    Send(FrameMessage(frame, gripper, stem), where_);
    const double harness_ms = MsSince(t0);
    const json answer = Receive(options_.timeout_s, where_);
    const auto t1 = Clock::now();
    double compute_ms = -1.0;
    belief_ = ParseBelief(answer, frame.index(), &compute_ms);
    RemoveFramePngs(stem);
    belief_.timing = StackTiming{};
    belief_.timing.total_ms = MsSince(t0);
    belief_.timing.protocol_ms =
        compute_ms >= 0.0 ? std::max(0.0, belief_.timing.total_ms - compute_ms)
                          : harness_ms + MsSince(t1);
    last_index_ = frame.index();
  }

  void Displace(int id, const Eigen::Vector3d& delta_W) override {
    where_ = "displace of object " + std::to_string(id) + " after frame " +
             std::to_string(last_index_);
    Send(json{{"type", "displace"}, {"id", id}, {"delta", {delta_W.x(), delta_W.y(), delta_W.z()}}},
         where_);
    const json answer = Receive(options_.timeout_s, where_);
    double compute_ms = -1.0;
    const StackTiming timing = belief_.timing;
    belief_ = ParseBelief(answer, last_index_, &compute_ms);
    belief_.timing = timing;
  }

  const Belief& belief() const override { return belief_; }

 private:
  static std::string FrameStem(int index) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", index);
    return name;
  }

  [[noreturn]] void Fail(const std::string& where, const std::string& what) {
    throw std::runtime_error("stack '" + options_.command + "': " + where + ": " + what);
  }

  void WriteFramePngs(const perception::RgbdFrame& frame, const std::string& stem) {
    cv::Mat& depth_mm = depth_mm_;
    depth_mm.create(frame.depth().size(), CV_16UC1);
    for (int v = 0; v < depth_mm.rows; ++v) {
      const float* in = frame.depth().ptr<float>(v);
      std::uint16_t* out = depth_mm.ptr<std::uint16_t>(v);
      for (int u = 0; u < depth_mm.cols; ++u) {
        const float m = in[u];
        out[u] = std::isfinite(m) && m > 0.0f
                     ? static_cast<std::uint16_t>(std::min(65535.0f, std::round(m * 1000.0f)))
                     : std::uint16_t{0};
      }
    }
    if (!WriteBytes(stem + "_rgb.png", png_.Encode(frame.rgb())) ||
        !WriteBytes(stem + "_depth.png", png_.Encode(depth_mm))) {
      Fail(where_, stem + "_*.png: cannot write the frame's images");
    }
  }

  static bool WriteBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    return static_cast<bool>(out);
  }

  static void RemoveFramePngs(const std::string& stem) {
    std::error_code ec;
    std::filesystem::remove(stem + "_rgb.png", ec);
    std::filesystem::remove(stem + "_depth.png", ec);
  }

  static json FrameMessage(const perception::RgbdFrame& frame, const kb::GripperState& gripper,
                           const std::string& stem) {
    const perception::CameraIntrinsics& K = frame.K();
    const Eigen::Matrix4d X = frame.X_WC().matrix();
    json rows = json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({X(r, 0), X(r, 1), X(r, 2), X(r, 3)});
    return json{{"type", "frame"},
                {"index", frame.index()},
                {"stamp_s", frame.stamp_s()},
                {"rgb", stem + "_rgb.png"},
                {"depth", stem + "_depth.png"},
                {"depth_unit_m", 0.001},
                {"camera",
                 {{"width", K.width()},
                  {"height", K.height()},
                  {"fx", K.fx()},
                  {"fy", K.fy()},
                  {"cx", K.cx()},
                  {"cy", K.cy()},
                  {"min_range_m", K.min_range_m()},
                  {"max_range_m", K.max_range_m()}}},
                {"X_WC", rows},
                {"gripper",
                 {{"holding", gripper.holding},
                  {"p_W", {gripper.p_W.x(), gripper.p_W.y(), gripper.p_W.z()}}}}};
  }

  void Send(const json& message, const std::string& where) {
    if (!child_.WriteLine(message.dump())) {
      const std::string ended = child_.Ended(1.0);
      Fail(where, ended.empty() ? "stopped reading its input" : ended + " (it reads no more)");
    }
  }

  json Receive(double timeout_s, const std::string& where) {
    std::string line;
    switch (child_.ReadLine(timeout_s, &line)) {
      case ChildProcess::Read::kLine:
        break;
      case ChildProcess::Read::kTimeout: {
        child_.Kill();
        char s[64];
        std::snprintf(s, sizeof s, "%g", timeout_s);
        Fail(where, std::string("no answer within ") + s + " s (killed; see --stack-timeout)");
      }
      case ChildProcess::Read::kClosed: {
        const std::string ended = child_.Ended(2.0);
        Fail(where, (ended.empty() ? "closed its output" : ended) + " before answering");
      }
      case ChildProcess::Read::kTooLong:
        Fail(where, "answered a line longer than 64 MiB");
    }
    try {
      return ParseStackMessage(line);
    } catch (const std::invalid_argument& e) {
      Fail(where, e.what());
    }
  }

  void CheckHello(const json& answer) {
    try {
      CheckStackHello(answer);
    } catch (const std::invalid_argument& e) {
      Fail("hello", e.what());
    }
  }

  Belief ParseBelief(const json& answer, int index, double* compute_ms) {
    try {
      return ParseStackBelief(answer, index, compute_ms);
    } catch (const std::invalid_argument& e) {
      Fail(where_, e.what());
    }
  }

  ExternalStackOptions options_;
  FramesFolder frames_;
  gen::PngEncoder png_{1};  // Huffman-coded: several times faster than OpenCV's encoder
  cv::Mat depth_mm_;
  ChildProcess child_;
  Belief belief_;
  std::string where_ = "hello";
  int last_index_ = -1;
};

}  // namespace

StackFactory ExternalStackFactory(const ExternalStackOptions& options) {
  if (options.command.empty()) throw std::invalid_argument("--stack-cmd: the command is empty");
  if (!(options.timeout_s > 0.0) || !(options.start_timeout_s > 0.0)) {
    throw std::invalid_argument("--stack-timeout: must be a positive number of seconds");
  }
  return [options](const StackContext& context) -> std::unique_ptr<Stack> {
    return std::make_unique<ExternalStack>(options, context);
  };
}

}  // namespace scenecheck::harness
