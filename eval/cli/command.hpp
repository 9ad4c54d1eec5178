#pragma once
// Self-registration of CLI subcommands. Each cmd_*.cpp / bench_*.cpp file
// registers a setup function that adds its subcommand to a parent command
// ("" = top level, "inspect", "bench"); `order` sorts --help listings.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace bml::bench {
class Report;
}

namespace bml::cli {

using Setup = void (*)(CLI::App& parent);

struct Registrar {
  Registrar(const char* parent, int order, Setup setup);
};

// Adds every registered subcommand under its parent; parents are created first.
void register_all(CLI::App& app);

// Adds `bench <name>`: runs `run` into a report, prints it, and with
// --json FILE writes every printed figure as JSON.
CLI::App* add_bench_suite(CLI::App& bench, const std::string& name, const std::string& description,
                          std::function<void(bench::Report&)> run);

// The --threads value (>= 1), applied to TBB by main before any command runs.
int thread_count();

}  // namespace bml::cli

#define BML_CLI_CONCAT2(a, b) a##b
#define BML_CLI_CONCAT(a, b) BML_CLI_CONCAT2(a, b)
#define BML_CLI_COMMAND(parent, order, setup) \
  static const ::bml::cli::Registrar BML_CLI_CONCAT(bml_cli_registrar_, __LINE__)(parent, order, setup)
