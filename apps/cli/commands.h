#pragma once
// The boldray commands: each adds its subcommand and options to the CLI11 app.

#include <CLI/CLI.hpp>
#include <memory>

#include "boldray/engine/session.h"
#include "boldray/engine/study.h"
#include "boldray/figure/study_figure.h"
#include "boldray/frontend/command_line.h"

namespace boldray::cli {

void addInfoCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addSynthCommand(CLI::App& app);
void addDemoCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addViewCommand(CLI::App& app);
void addBatchCommand(CLI::App& app);
void addExportCommand(CLI::App& app);
void addClustersCommand(CLI::App& app);
void addOptionsCommand(CLI::App& app);
void addGlmCommand(CLI::App& app);
void addColormapsCommand(CLI::App& app);
void addFigureCommand(CLI::App& app);

/// The words after the command's name, as the shell gave them (`export` hands them to the page).
const std::vector<std::string>& commandArguments();

/// Says once, on stderr, why `requested` ("auto") renders on the CPU here; nothing otherwise.
void printRendererNotice(const std::string& requested);

/// Study::load with a progress bar (stage and percent) on a terminal, for a load longer than a
/// second; nothing when stderr is not a terminal.
std::unique_ptr<engine::Study> loadStudy(const engine::LoadOptions& load);

/// The figure layer's request for `furniture` (figure's `layout` and `title`).
figure::FigureRequest requestOf(const frontend::FurnitureOptions& furniture,
                                const std::string& layout = "", const std::string& title = "");

/// Prints warnings to stderr, one line each, prefixed "warning: ".
void printWarnings(const std::vector<std::string>& warnings);

}  // namespace boldray::cli
