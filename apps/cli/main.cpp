// boldray: volume ray casting of structural and functional MRI (NIfTI).

#include <malloc.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "boldray/frontend/command_line.h"
#include "boldray/util/error.h"
#include "commands.h"

namespace boldray::cli {
namespace {
std::vector<std::string> gCommandArguments;
}  // namespace

const std::vector<std::string>& commandArguments() {
  return gCommandArguments;
}
}  // namespace boldray::cli

int main(int argc, char** argv) {
#ifdef M_MMAP_THRESHOLD
  // Voxel buffers of a megabyte or more come from mmap, so that freeing one (a file's compressed
  // bytes, the raw anatomy once bricked) gives its memory back at once. glibc's default raises
  // the threshold after the first large free, and later buffers freed inside the heap stay
  // resident (dataset 2's peak: +20 MB).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
  CLI::App app{"boldray — volume ray casting of structural MRI and 4D functional MRI (NIfTI)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "boldray 0.1.0");
  boldray::cli::addInfoCommand(app);
  boldray::cli::addRenderCommand(app);
  boldray::cli::addSynthCommand(app);
  boldray::cli::addDemoCommand(app);
  boldray::cli::addBenchCommand(app);
  boldray::cli::addViewCommand(app);
  boldray::cli::addBatchCommand(app);
  boldray::cli::addExportCommand(app);
  boldray::cli::addClustersCommand(app);
  boldray::cli::addOptionsCommand(app);
  boldray::cli::addGlmCommand(app);
  boldray::cli::addColormapsCommand(app);
  boldray::cli::addFigureCommand(app);
  // CLI11 would print the main help for `boldray nonsense --help` and exit 0: a word that is
  // not a command is an error naming the commands.
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool isCommand = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known += (known.empty() ? "" : ", ") + sub->get_name();
      isCommand = isCommand || sub->check_name(argv[1]);
    }
    if (!isCommand) {
      std::fprintf(stderr, "boldray: error: unknown command '%s' (known: %s)\n", argv[1],
                   known.c_str());
      return 1;
    }
  }
  try {
    for (int i = 2; i < argc; ++i) boldray::cli::gCommandArguments.emplace_back(argv[i]);
    if (argc > 1 && argv[1][0] != '-') {
      // --scene FILE: the scene's options that the command has, before the command line's own.
      const CLI::App* command = app.get_subcommand(argv[1]);
      auto known = [command](const std::string& name) {
        return name != "scene" && name != "save-scene" &&
               command->get_option_no_throw("--" + name) != nullptr;
      };
      boldray::cli::gCommandArguments =
          boldray::frontend::withScene(boldray::cli::gCommandArguments, known);
    }
    std::vector<std::string> reversed(boldray::cli::gCommandArguments.rbegin(),
                                      boldray::cli::gCommandArguments.rend());
    if (argc > 1) reversed.emplace_back(argv[1]);  // CLI11 takes the words last first
    app.name(argv[0]);  // as parse(argc, argv) names it, for the usage lines
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const boldray::Error& e) {
    std::fprintf(stderr, "boldray: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "boldray: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boldray: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
