// The biotrack command: git-style subcommands over the libraries (the README).
// Thin by design: it parses, calls the libraries and writes files; exit codes are 0 success,
// 1 bad usage or input, 2 a verification failed, 3 the optimizer or integrator failed, 4 an
// internal error (a bug in biotrack).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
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
  RegisterFilter(root, &commands);
  RegisterFitModel(root, &commands);
  RegisterTune(root, &commands);
  RegisterEvaluate(root, &commands);
  RegisterCampaign(root, &commands);
  RegisterMerge(root, &commands);
  RegisterSchema(root, &commands);
  // A first word that names no subcommand: say which word, and the closest subcommand (CLI11
  // would only say that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names, hint;
    int best = 3;
    bool known = false;
    for (const Command& c : commands) {
      const std::string& name = c.app->get_name();
      known = known || name == word;
      names += (names.empty() ? "" : ", ") + name;
      const int d = biotrack::EditDistance(word, name);
      if (d < best) {
        best = d;
        hint = " (did you mean '" + name + "'?)";
      }
    }
    if (!known) {
      std::cerr << "error: unknown subcommand '" << word << "'" << hint
                << "; the subcommands are: " << names << "\n";
      return kExitBadInput;
    }
  }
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
  } catch (const YAML::Exception& e) {
    // A reader that let a library error through: still bad input, not a numerical failure.
    std::cerr << "error: unreadable input (YAML): " << e.msg << "\n";
    return kExitBadInput;
  } catch (const nlohmann::json::exception& e) {
    std::string what = e.what();
    const auto tag = what.find("] ");
    if (tag != std::string::npos) what = what.substr(tag + 2);
    std::cerr << "error: unreadable input (JSON): " << what << "\n";
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory\n";
    return kExitNumericalFailure;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path that cannot be read, written or created: the user's input or machine.
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::logic_error& e) {
    // std::invalid_argument, out_of_range, ...: biotrack broke its own invariant.
    std::cerr << "internal error (a bug in biotrack " << biotrack::kVersion << " "
              << biotrack::kGitRevision << "; please report it with the command line): " << e.what()
              << "\n";
    return kExitInternalError;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitNumericalFailure;
  }
  return kExitBadInput;
}
