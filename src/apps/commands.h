#pragma once
/// Subcommand registration for the `gesture2path` CLI. Each module's commands live in their own
/// cmd_<module>.cc; subcommands only parse arguments and call library functions.

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace g2p::apps {

/// --config FILE and repeatable --set a.b=value overrides, shared by commands that take a config.
struct ConfigArgs {
  std::string config;
  std::vector<std::string> overrides;
};
void AddConfigOptions(CLI::App* cmd, ConfigArgs* args, const std::string& default_config = "");

/// "0,0.6,1.6" -> {0, 0.6, 1.6}. Throws g2p::Error naming `flag` and the first item that is not a
/// number (an empty item counts as one).
std::vector<double> ParseNumberList(const std::string& text, const std::string& flag);

/// Runs the CLI: catches g2p::Error (and other exceptions), prints one line, returns non-zero.
int Main(int argc, char** argv);

void AddGridCommands(CLI::App& app, CLI::App& bench);
void AddMpcCommands(CLI::App& app, CLI::App& bench);
void AddSimCommands(CLI::App& app, CLI::App& bench);
void AddDataCommands(CLI::App& app, CLI::App& bench);
void AddModelCommands(CLI::App& app, CLI::App& bench);
void AddPolicyCommands(CLI::App& app, CLI::App& bench);
void AddEvalCommands(CLI::App& app, CLI::App& bench);

}  // namespace g2p::apps
