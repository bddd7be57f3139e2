#pragma once
// Shared by the libFuzzer targets: a scratch folder per process and the expected-error wrapper.
//
// The contract every target checks: bad input may only end in g2p::Error (the CLI prints it and
// exits 1). Any other exception escapes the wrapper and aborts the run, as does a crash, a
// sanitizer report, a leak or a hang (libFuzzer's -timeout): each is a finding.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace g2p::fuzz {

/// A folder for this process's scratch files (under /dev/shm when present: no disk I/O).
const std::string& ScratchDir();
/// Writes `bytes` to `path` (replacing it).
void WriteBytes(const std::string& path, std::string_view bytes);
/// The input cut at every "\n%%\n" (the separator the seed corpus uses between parts).
std::vector<std::string_view> SplitParts(const uint8_t* data, size_t size);
/// Runs `f`; a g2p::Error (the tool's "bad input" answer) is swallowed, anything else escapes.
void ExpectOnlyProjectErrors(const std::function<void()>& f);

}  // namespace g2p::fuzz
