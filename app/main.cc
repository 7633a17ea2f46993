// SPDX-License-Identifier: MIT
// bodyfit: fit a 3D body to the 2D keypoints of a photo. `bodyfit <command> --help`.
#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <cstdlib>
#include <iostream>
#include <string>

#include "bodyfit/core/error.h"
#include "commands.h"

namespace bodyfit {

std::string DefaultModelPath() {
  if (const char* env = std::getenv("BODYFIT_MODEL")) return env;
  return BODYFIT_DEFAULT_MODEL;
}

}  // namespace bodyfit

int main(int argc, char** argv) {
  // Ceres logs through glog (e.g. "Terminating: Residual and Jacobian evaluation failed." at
  // ERROR): keep it off the user's terminal. The fitter reports those reasons itself
  // (FitResult::message), and the app prints them as its own one-line messages.
  FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"bodyfit " BODYFIT_VERSION " - fit a 3D human body (pose and shape) to 2D keypoints", "bodyfit"};
  app.set_version_flag("--version", "bodyfit " BODYFIT_VERSION);
  app.require_subcommand(1);
  app.footer("Exit codes: 0 ok, 1 bad input or data, 2 bad command line, 3 nothing could be fitted.");
  bodyfit::CommandRunner runner;
  bodyfit::RegisterModelCommands(&app, &runner);
  bodyfit::RegisterFitCommand(&app, &runner);
  bodyfit::RegisterPriorCommands(&app, &runner);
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
