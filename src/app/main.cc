// The biotrack command: git-style subcommands over the libraries (the README).
// Thin by design: it parses, calls the libraries and writes files; exit codes are 0 success,
// 1 bad usage or input, 2 a verification failed, 3 the optimizer or integrator failed.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>

#include "biotrack/core/error.h"
#include "biotrack/core/version.h"
#include "common.h"

int main(int argc, char** argv) {
  using namespace biotrack::app;
  CLI::App root{
      "biotrack: simulate, tune, verify and deploy the bioinspired hybrid tracking controller of "
      "a differential-drive robot (backstepping + shunting neurons, sliding-mode torque law, "
      "adaptive sliding innovation filters)."};
  root.require_subcommand(1);
  root.set_version_flag("--version", std::string("biotrack ") + biotrack::kVersion + " (" +
                                         biotrack::kGitRevision + ")");
  root.footer("Run 'biotrack <subcommand> --help' for a subcommand's options.");
  std::vector<Command> commands;
  RegisterSimulate(root, &commands);
  RegisterPaperTables(root, &commands);
  RegisterVerify(root, &commands);
  RegisterExport(root, &commands);
  RegisterReport(root, &commands);
  RegisterFitNoise(root, &commands);
  RegisterTune(root, &commands);
  RegisterEvaluate(root, &commands);
  RegisterCampaign(root, &commands);
  RegisterMerge(root, &commands);
  RegisterSchema(root, &commands);
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = root.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  try {
    for (const Command& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const biotrack::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const biotrack::NumericalError& e) {
    std::cerr << "numerical failure: " << e.what() << "\n";
    return kExitNumericalFailure;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory\n";
    return kExitNumericalFailure;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitNumericalFailure;
  }
  return kExitBadInput;
}
