#pragma once
// The boldray commands: each adds its subcommand and options to the CLI11 app.

#include <CLI/CLI.hpp>

namespace boldray::cli {

void addInfoCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addSynthCommand(CLI::App& app);
void addDemoCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addViewCommand(CLI::App& app);

/// Says once, on stderr, why `requested` ("auto") renders on the CPU here; nothing otherwise.
void printRendererNotice(const std::string& requested);

/// Prints warnings to stderr, one line each, prefixed "warning: ".
void printWarnings(const std::vector<std::string>& warnings);

}  // namespace boldray::cli
