// libFuzzer target: the project's YAML config loader with an overlay and --set overrides.
// Input: base YAML, then optionally "\n%%\n" overlay YAML, then "\n%%\n" override lines
// ("a.b=value", one per line). Loaded as the whole project's config (every section and
// Validate() of the CLI's `collect`, `train`, `study`, `run`). A loaded config must write back
// to YAML that loads to the same YAML (the resolved config that runs store beside their output).

#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "g2p/core/config.h"
#include "g2p/eval/project_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace g2p;
  const auto parts = fuzz::SplitParts(data, size);
  const std::string dir = fuzz::ScratchDir();
  std::vector<std::string> files = {dir + "/base.yaml"};
  fuzz::WriteBytes(files[0], parts[0]);
  if (parts.size() > 1) {
    files.push_back(dir + "/overlay.yaml");
    fuzz::WriteBytes(files[1], parts[1]);
  }
  std::vector<std::string> overrides;
  for (size_t p = 2; p < parts.size(); ++p) {
    std::string_view rest = parts[p];
    while (!rest.empty()) {
      const size_t nl = rest.find('\n');
      overrides.emplace_back(rest.substr(0, nl));
      rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
    }
  }
  fuzz::ExpectOnlyProjectErrors([&] {
    const auto cfg = LoadConfig<eval::ProjectConfig>(files, overrides);
    const std::string yaml = ToYaml(cfg);
    const std::string again = ToYaml(ParseConfigString<eval::ProjectConfig>(yaml, "<resolved>"));
    if (again != yaml) std::abort();  // the resolved config must load back to itself
  });
  return 0;
}
