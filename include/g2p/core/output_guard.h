#pragma once
/// Guards for outputs that hold finished work (a dataset, a training run folder, a report folder):
/// one writer at a time (an advisory lock), no writing over a finished output without
/// --overwrite, the keys in which the config of an output and of this run differ (--resume), and
/// the temporary files an interrupted writer left behind.
///
///   OutputLock lock(out, OutputKind::kFile);   // throws: "out is in use by PID 123 (...)"
///   RefuseOverwrite(out, fs::exists(out), request.overwrite, "a finished dataset", "...");
///   RemoveStaleTemps(dir, "demos.h5.");        // with the lock held

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace g2p {

/// A file output locks "<file>.lock" beside it; a folder output "<folder>/.lock" inside it.
enum class OutputKind { kFile, kFolder };

/// The lock file of `output` (see OutputKind).
std::string LockPathFor(const std::string& output, OutputKind kind);

/// An exclusive advisory lock (flock(2), LOCK_NB) on an output, held while the object lives. The
/// lock file holds the holder's PID and is removed on release (a file left by a killed process is
/// locked by nobody and taken over). Forked children share the lock; exec'd programs do not.
/// Throws g2p::Error "<output> is in use by PID N (another gesture2path run); wait for it or
/// stop it" when another process holds the lock, or naming the lock file when it cannot be made.
class OutputLock {
 public:
  OutputLock(const std::string& output, OutputKind kind);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  const std::string& lock_path() const { return lock_path_; }

 private:
  std::string lock_path_;
  int fd_ = -1;
  long owner_ = 0;  // the PID that took the lock
};

/// Throws g2p::Error "<path> already holds <what>; pass --overwrite to replace it<hint>, or choose
/// another --out" when `exists` and not `overwrite`. `hint` is appended as is (", --resume to
/// continue it").
void RefuseOverwrite(const std::string& path, bool exists, bool overwrite, const std::string& what,
                     const std::string& hint = "");

/// The dotted keys ("collect.counts.left") whose values differ between two JSON configs, in the
/// order of `a` then the keys only `b` has. Objects recurse; arrays and scalars compare whole;
/// a key that only one side has counts as different.
std::vector<std::string> ConfigDiff(const nlohmann::ordered_json& a,
                                    const nlohmann::ordered_json& b);

/// The differing keys with both values, "collect.counts.left: 40 -> 1, sim.dt: 0.1 -> 0.2"
/// (`was` first), at most `max_keys` of them and then "and N more"; "" when none differ.
std::string DescribeConfigDiff(const nlohmann::ordered_json& was,
                               const nlohmann::ordered_json& now, size_t max_keys = 6);

/// Removes the temporary files (TempPathFor: "<name>.tmp-<pid>") in `dir` whose name starts with
/// `prefix` and whose writing process no longer runs; returns how many. Call it with the output's
/// lock held: no live writer of the output can own them then. A missing `dir` is no error.
int RemoveStaleTemps(const std::string& dir, const std::string& prefix = "");

/// Runs `write` (which writes `path`) in a forked child process and waits for it. A g2p::Error it
/// throws is thrown here with the same message; a crash is a g2p::Error naming `path`, the signal
/// and the cause ("No space left on device" when its file system is full), and the child's
/// temporary file of `path` (TempPathFor with the child's PID) is removed. For a library that
/// fails hard on an I/O error: libhdf5 1.10's H5Ocopy segfaults when the disk fills up.
void WriteInChildProcess(const std::string& path, const std::function<void()>& write);

}  // namespace g2p
