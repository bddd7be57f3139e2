#include "fuzz_util.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "g2p/core/error.h"

namespace g2p::fuzz {

const std::string& ScratchDir() {
  static const std::string dir = [] {
    namespace fs = std::filesystem;
    const fs::path root = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path d = root / ("g2p_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d.string();
  }();
  static const bool cleanup = [] {  // libFuzzer ends with exit(): the folder goes with it
    return std::atexit([] {
             std::error_code ignored;
             std::filesystem::remove_all(dir, ignored);
           }) == 0;
  }();
  (void)cleanup;
  return dir;
}

void WriteBytes(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

std::vector<std::string_view> SplitParts(const uint8_t* data, size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSep = "\n%%\n";
  std::vector<std::string_view> parts;
  size_t start = 0;
  for (size_t at; (at = all.find(kSep, start)) != std::string_view::npos; start = at + kSep.size())
    parts.push_back(all.substr(start, at - start));
  parts.push_back(all.substr(start));
  return parts;
}

void ExpectOnlyProjectErrors(const std::function<void()>& f) {
  try {
    f();
  } catch (const g2p::Error&) {
  }
}

}  // namespace g2p::fuzz
