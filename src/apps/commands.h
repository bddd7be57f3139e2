#pragma once
/// Subcommand registration for the `gesture2path` CLI. Each module's commands live in their own
/// cmd_<module>.cc; subcommands only parse arguments and call library functions.

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace g2p::apps {

/// Repeatable --config FILE (a base and overlays, later files override earlier ones) and
/// repeatable --set a.b=value overrides, shared by commands that take a config.
struct ConfigArgs {
  std::vector<std::string> configs;
  std::vector<std::string> overrides;
};
/// The demo's config, the default of collect, run and study (paths relative to the repository).
inline const std::vector<std::string> kDemoConfigs = {"configs/demo.yaml", "configs/tuned.yaml"};
void AddConfigOptions(CLI::App* cmd, ConfigArgs* args,
                      const std::vector<std::string>& default_configs = {});

/// "0,0.6,1.6" -> {0, 0.6, 1.6}. Throws g2p::Error naming `flag` and the first item that is not a
/// number (an empty item counts as one).
std::vector<double> ParseNumberList(const std::string& text, const std::string& flag);

/// Runs the CLI: catches g2p::Error (and other exceptions), prints one line, returns non-zero.
/// Exit status: 0 done, 1 an error (g2p::Error: bad input, a missing file ...), 2 an unexpected
/// error or bad flags, 130 stopped by Ctrl-C with what was done kept (as a shell reports SIGINT).
int Main(int argc, char** argv);
/// For a command that ends without an error but not complete (130 after Ctrl-C): Main's status.
void SetExitStatus(int status);

void AddGridCommands(CLI::App& app, CLI::App& bench);
void AddMpcCommands(CLI::App& app, CLI::App& bench);
void AddSimCommands(CLI::App& app, CLI::App& bench);
void AddDataCommands(CLI::App& app, CLI::App& bench);
void AddModelCommands(CLI::App& app, CLI::App& bench);
void AddPolicyCommands(CLI::App& app, CLI::App& bench);
void AddEvalCommands(CLI::App& app, CLI::App& bench);

}  // namespace g2p::apps
