#include "g2p/core/output_guard.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"

namespace g2p {
namespace fs = std::filesystem;

std::string LockPathFor(const std::string& output, OutputKind kind) {
  std::string out = output;
  while (out.size() > 1 && out.back() == '/') out.pop_back();
  return kind == OutputKind::kFolder ? out + "/.lock" : out + ".lock";
}

namespace {

// the PID the holder wrote into the lock file ("?" while it has not written it yet)
std::string HolderPid(int fd) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof(buf) - 1, 0);
    std::string pid(buf, n > 0 ? size_t(n) : 0);
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    if (!pid.empty()) return pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return "?";
}

// whether `fd` is still the file at `path` (a releasing holder removes the file after we opened
// it; locking the removed file would lock nothing)
bool IsFileAt(int fd, const std::string& path) {
  struct stat a {}, b {};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
         a.st_dev == b.st_dev;
}

}  // namespace

OutputLock::OutputLock(const std::string& output, OutputKind kind)
    : lock_path_(LockPathFor(output, kind)) {
  MakeDirs(fs::path(lock_path_).parent_path().string());
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) Fail("cannot create the lock file '{}': {}", lock_path_, std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string pid = err == EWOULDBLOCK ? HolderPid(fd) : "";
      ::close(fd);
      if (err == EWOULDBLOCK)
        Fail("{} is in use by PID {} (another gesture2path run); wait for it or stop it", output,
             pid);
      Fail("cannot lock '{}': {}", lock_path_, std::strerror(err));
    }
    if (IsFileAt(fd, lock_path_))
      fd_ = fd;
    else
      ::close(fd);
  }
  Require(fd_ >= 0, "cannot lock '{}': it keeps being replaced", lock_path_);
  // the PID is for the message of a second writer only: a full disk does not stop the lock
  const std::string pid = std::to_string(::getpid()) + "\n";
  [[maybe_unused]] const bool wrote =
      ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) == ssize_t(pid.size());
  owner_ = ::getpid();
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  // a forked child that returns through this destructor leaves the parent's lock alone
  if (::getpid() == owner_) ::unlink(lock_path_.c_str());
  ::close(fd_);
}

void RefuseOverwrite(const std::string& path, bool exists, bool overwrite, const std::string& what,
                     const std::string& hint) {
  Require(!exists || overwrite,
          "{} already holds {}; pass --overwrite to replace it{}, or choose another --out", path,
          what, hint);
}

namespace {

void Walk(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b,
          const std::string& prefix, std::vector<std::string>* keys) {
  if (!a.is_object() || !b.is_object()) {
    if (a != b) keys->push_back(prefix.empty() ? "(the whole config)" : prefix);
    return;
  }
  auto join = [&](const std::string& key) { return prefix.empty() ? key : prefix + "." + key; };
  for (auto it = a.begin(); it != a.end(); ++it) {
    if (b.contains(it.key()))
      Walk(it.value(), b.at(it.key()), join(it.key()), keys);
    else
      keys->push_back(join(it.key()));
  }
  for (auto it = b.begin(); it != b.end(); ++it)
    if (!a.contains(it.key())) keys->push_back(join(it.key()));
}

// the value at dotted `key` ("(absent)" when there is none), at most 40 characters
std::string ValueAt(const nlohmann::ordered_json& j, const std::string& key) {
  const nlohmann::ordered_json* node = &j;
  size_t pos = 0;
  while (key != "(the whole config)" && pos <= key.size()) {
    const size_t dot = std::min(key.find('.', pos), key.size());
    const std::string part = key.substr(pos, dot - pos);
    if (!node->is_object() || !node->contains(part)) return "(absent)";
    node = &node->at(part);
    pos = dot + 1;
  }
  std::string text = node->dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

}  // namespace

std::vector<std::string> ConfigDiff(const nlohmann::ordered_json& a,
                                    const nlohmann::ordered_json& b) {
  std::vector<std::string> keys;
  Walk(a, b, "", &keys);
  return keys;
}

std::string DescribeConfigDiff(const nlohmann::ordered_json& was,
                               const nlohmann::ordered_json& now, size_t max_keys) {
  const std::vector<std::string> keys = ConfigDiff(was, now);
  std::string text;
  for (size_t i = 0; i < keys.size() && i < max_keys; ++i)
    text += (i ? ", " : "") + keys[i] + ": " + ValueAt(was, keys[i]) + " -> " + ValueAt(now, keys[i]);
  if (keys.size() > max_keys) text += fmt::format(" and {} more", keys.size() - max_keys);
  return text;
}

int RemoveStaleTemps(const std::string& dir, const std::string& prefix) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const size_t tmp = name.rfind(".tmp-");
    if (!name.starts_with(prefix) || tmp == std::string::npos || !entry.is_regular_file(ec))
      continue;
    const std::string digits = name.substr(tmp + 5);
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const long pid = std::stol(digits);
    const bool alive = pid == ::getpid() || ::kill(pid_t(pid), 0) == 0 || errno != ESRCH;
    if (!alive && fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

namespace {

// the bytes free for new data on the file system that holds `path` (-1: unknown)
long long FreeBytesAt(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  struct statvfs s {};
  if (::statvfs(dir.c_str(), &s) != 0) return -1;
  return static_cast<long long>(s.f_bavail) * static_cast<long long>(s.f_frsize);
}

// all of `fd` (the child's error message)
std::string ReadAll(int fd) {
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd, buf, sizeof(buf))) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buf, size_t(n));
  }
  return text;
}

}  // namespace

void WriteInChildProcess(const std::string& path, const std::function<void()>& write) {
  int pipe_fds[2];
  Require(::pipe2(pipe_fds, O_CLOEXEC) == 0, "cannot write '{}': pipe: {}", path,
          std::strerror(errno));
  std::fflush(nullptr);
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(pipe_fds[0]), ::close(pipe_fds[1]);
    Fail("cannot write '{}': fork: {}", path, std::strerror(errno));
  }
  if (child == 0) {
    ::close(pipe_fds[0]);
    int code = 0;
    try {
      write();
    } catch (const std::exception& e) {
      const std::string message = e.what();
      [[maybe_unused]] const ssize_t n = ::write(pipe_fds[1], message.data(), message.size());
      code = 1;
    }
    std::fflush(nullptr);
    ::_exit(code);
  }
  ::close(pipe_fds[1]);
  const std::string message = ReadAll(pipe_fds[0]);
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  std::error_code ec;
  fs::remove(path + ".tmp-" + std::to_string(child), ec);
  if (WIFEXITED(status)) Fail("{}", message.empty() ? "cannot write '" + path + "'" : message);
  const long long free_bytes = FreeBytesAt(path);
  const std::string cause = free_bytes >= 0 && free_bytes < (1 << 20)
                                ? "No space left on device"
                                : fmt::format("{} bytes free", free_bytes);
  Fail("cannot write '{}': {} (the writer died of signal {}: {})", path, cause,
       WIFSIGNALED(status) ? WTERMSIG(status) : -1,
       WIFSIGNALED(status) ? ::strsignal(WTERMSIG(status)) : "?");
}

}  // namespace g2p
