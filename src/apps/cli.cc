#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>

#include "commands.h"
#include "g2p/core/error.h"
#include "g2p/core/log.h"

namespace g2p::apps {

std::vector<double> ParseNumberList(const std::string& text, const std::string& flag) {
  std::vector<double> out;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    Require(!item.empty() && used == item.size(),
            "{}: '{}' is not a number (expected comma-separated numbers, got '{}')", flag, item,
            text);
    out.push_back(v);
    pos = comma + 1;
  }
  return out;
}

void AddConfigOptions(CLI::App* cmd, ConfigArgs* args,
                      const std::vector<std::string>& default_configs) {
  args->configs = default_configs;
  std::string fallback;
  for (const auto& c : default_configs) fallback += (fallback.empty() ? "" : " + ") + c;
  cmd->add_option("--config,-c", args->configs,
                  "YAML config file; repeat to overlay files, later ones override earlier ones "
                  "(e.g. --config configs/demo.yaml --config configs/tuned.yaml); " +
                      (fallback.empty() ? std::string("defaults when omitted")
                                        : "default: " + fallback))
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--set", args->overrides,
                  "override a config key, e.g. --set mpc.horizon=40 (repeatable)");
}

namespace {
int exit_status = 0;  // what Main returns when the command raised no error
}  // namespace

void SetExitStatus(int status) { exit_status = status; }

int Main(int argc, char** argv) {
  CLI::App app{"gesture2path: gesture-aware navigation by imitation learning + iLQR MPC"};
  app.require_subcommand(1);
  std::string level = "info";
  app.add_option("--log-level", level, "trace|debug|info|warn|error|off")->capture_default_str();
  CLI::App& bench = *app.add_subcommand("bench", "measure speed; prints JSON with --json");
  bench.require_subcommand(1);
#ifdef G2P_HAVE_GRID
  AddGridCommands(app, bench);
#endif
#ifdef G2P_HAVE_MPC
  AddMpcCommands(app, bench);
#endif
#ifdef G2P_HAVE_SIM
  AddSimCommands(app, bench);
#endif
#ifdef G2P_HAVE_DATA
  AddDataCommands(app, bench);
#endif
#ifdef G2P_HAVE_MODEL
  AddModelCommands(app, bench);
#endif
#ifdef G2P_HAVE_POLICY
  AddPolicyCommands(app, bench);
#endif
#ifdef G2P_HAVE_EVAL
  AddEvalCommands(app, bench);
#endif
  app.parse_complete_callback([&] { log::Init(level); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are 0; every bad flag is 2 (CLI11's own codes are 100-127)
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "gesture2path: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gesture2path: unexpected error: %s\n", e.what());
    return 2;
  }
  return exit_status;
}

}  // namespace g2p::apps
