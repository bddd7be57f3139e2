#pragma once
/// Files that are never half-written: write under a temporary name, then rename.

#include <functional>
#include <string>
#include <string_view>

namespace g2p {

/// The temporary name used for `path` while it is being written ("<path>.tmp-<pid>").
std::string TempPathFor(const std::string& path);

/// Writes `bytes` to `path` atomically; creates parent folders. Throws g2p::Error naming the path.
void WriteFileAtomic(const std::string& path, std::string_view bytes);

/// Calls `write(tmp_path)` and renames tmp_path to `path` when it returns; removes the temporary
/// file when it throws. For writers that need a file name (HDF5, cairo, torch::save).
void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Reads a whole file. Throws g2p::Error naming the path when it cannot be read.
std::string ReadFile(const std::string& path);

/// Creates `dir` and its parents. Throws g2p::Error naming the folder on failure.
void MakeDirs(const std::string& dir);

}  // namespace g2p
