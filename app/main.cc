// SPDX-License-Identifier: MIT
// bodyfit: fit a 3D body to the 2D keypoints of a photo. `bodyfit <command> --help`.
#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <cstdlib>
#include <iostream>
#include <string>

#include "bodyfit/core/asset_paths.h"
#include "bodyfit/core/error.h"
#include "commands.h"

namespace {

// The value of --assets DIR (or --assets=DIR) among the options before the command, where
// CLI11 parses it too; it is read first because the commands' defaults (shown in --help) are
// paths inside the assets folder.
std::string AssetsFlag(int argc, char** argv) {
  const std::string flag = "--assets";
  for (int i = 1; i < argc && argv[i][0] == '-'; ++i) {
    const std::string arg = argv[i];
    if (arg == flag && i + 1 < argc) return argv[i + 1];
    if (arg.compare(0, flag.size() + 1, flag + "=") == 0) return arg.substr(flag.size() + 1);
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  // Ceres logs through glog (e.g. "Terminating: Residual and Jacobian evaluation failed." at
  // ERROR): keep it off the user's terminal. The fitter reports those reasons itself
  // (FitResult::message), and the app prints them as its own one-line messages.
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"bodyfit " BODYFIT_VERSION " - fit a 3D human body (pose and shape) to 2D keypoints", "bodyfit"};
  app.set_version_flag("--version", "bodyfit " BODYFIT_VERSION);
  app.require_subcommand(1);
  app.footer("Exit codes: 0 ok, 1 bad input or data, 2 bad command line, 3 nothing could be fitted.");
  // The assets folder, once for the whole run (core/asset_paths.h; README "Installing").
  bodyfit::AssetSearch search;
  search.flag_dir = AssetsFlag(argc, argv);
  search.executable = bodyfit::ExecutablePath(argv[0]);
  search.install_rel = BODYFIT_INSTALL_ASSETS_REL;
  search.source_tree = BODYFIT_SOURCE_ASSETS_DIR;
  bodyfit::AssetPaths assets;
  try {
    assets = bodyfit::ResolveAssetPaths(search);
  } catch (const bodyfit::Error& e) {
    std::cerr << "bodyfit: error: " << e.what() << "\n";
    return search.flag_dir.empty() ? bodyfit::kExitBadInput : bodyfit::kExitUsage;
  }
  std::string assets_flag;
  app.add_option("--assets", assets_flag,
                 "Folder of the shipped data (body_model/, prior/); default: $BODYFIT_ASSETS, else the install "
                 "prefix's share/bodyfit, else the source tree's assets/ (now: " +
                     assets.dir + ", " + assets.source + ")");
  bodyfit::CommandRunner runner;
  bodyfit::RegisterModelCommands(&app, &runner, assets);
  bodyfit::RegisterFitCommand(&app, &runner, assets);
  bodyfit::RegisterPriorCommands(&app, &runner, assets);
  bodyfit::RegisterViewCommand(&app, &runner, assets);
  // An unknown first word is an error even with --help after it (CLI11 would print the help and
  // exit 0, so a typo in a script looked like success).
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->check_name(argv[1]);
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "bodyfit: error: unknown command '" << argv[1] << "' (commands: " << names << ")\n";
      return bodyfit::kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "bodyfit: error: " << e.what() << " (see bodyfit --help)\n";
    return bodyfit::kExitUsage;
  }
  try {
    return runner ? runner() : bodyfit::kExitUsage;
  } catch (const bodyfit::UsageError& e) {
    std::cerr << "bodyfit: error: " << e.what() << "\n";
    return bodyfit::kExitUsage;
  } catch (const bodyfit::Error& e) {
    std::cerr << "bodyfit: error: " << e.what() << "\n";
    return bodyfit::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "bodyfit: error: " << e.what() << "\n";
    return bodyfit::kExitBadInput;
  }
}
