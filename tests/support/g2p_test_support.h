#pragma once
/// Helpers shared by the tests (on every test target's include path, see g2p_test).

#include <sys/mount.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "g2p/core/error.h"

namespace g2p::test_support {

/// The message of the g2p::Error that `f` throws, or "<no error>" when it returns normally.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

/// A fresh, empty folder `<tmp>/g2p_<prefix>_<name>_<pid>` (per process: ctest runs the cases of
/// one file in parallel processes).
inline std::string FreshTempDir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("g2p_" + prefix + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// A small tmpfs of its own (`mount -t tmpfs -o size=<mb>m`) for disk-full tests, unmounted when
/// the object goes. Needs root (or CAP_SYS_ADMIN): `ok()` is false otherwise and `why()` says
/// why, for GTEST_SKIP.
class SmallTmpfs {
 public:
  explicit SmallTmpfs(int size_mb) {
    dir_ = (std::filesystem::temp_directory_path() /
            ("g2p_tmpfs_" + std::to_string(::getpid()) + "_" + std::to_string(++count())))
               .string();
    if (::geteuid() != 0) {
      why_ = "needs root to mount a tmpfs (mount -t tmpfs -o size=" + std::to_string(size_mb) + "m)";
      return;
    }
    std::filesystem::create_directories(dir_);
    const std::string options = "size=" + std::to_string(size_mb) + "m";
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, options.c_str()) != 0) {
      why_ = "cannot mount a tmpfs on " + dir_ + ": " + std::strerror(errno);
      std::filesystem::remove(dir_);
      return;
    }
    mounted_ = true;
  }
  ~SmallTmpfs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ec;
    std::filesystem::remove(dir_, ec);
  }
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;

  bool ok() const { return mounted_; }
  const std::string& why() const { return why_; }
  const std::string& dir() const { return dir_; }
  /// Bytes free for new data.
  long long FreeBytes() const {
    struct statvfs s {};
    ::statvfs(dir_.c_str(), &s);
    return static_cast<long long>(s.f_bavail) * static_cast<long long>(s.f_frsize);
  }
  /// Fills the file system with `<dir>/filler` until `leave` bytes are free (page granular).
  void FillLeaving(long long leave) {
    const std::string filler = dir_ + "/filler";
    std::ofstream out(filler, std::ios::binary | std::ios::app);
    const std::vector<char> page(4096, 'x');
    while (FreeBytes() > leave + 4096 && out.write(page.data(), 4096)) out.flush();
  }
  /// Frees the filler again.
  void Unfill() { std::filesystem::remove(dir_ + "/filler"); }
  /// The files under `dir` (recursively) whose name holds ".tmp-" (TempPathFor's temporaries).
  static std::vector<std::string> Temporaries(const std::string& dir) {
    std::vector<std::string> found;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
      if (e.path().filename().string().find(".tmp-") != std::string::npos)
        found.push_back(e.path().string());
    return found;
  }

 private:
  static int& count() {
    static int n = 0;
    return n;
  }
  std::string dir_, why_;
  bool mounted_ = false;
};

}  // namespace g2p::test_support
