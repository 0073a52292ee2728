#include "common.h"

#include <charconv>
#include <chrono>
#include <ctime>
#include <thread>

#include "biotrack/core/error.h"

namespace biotrack::app {

std::vector<Override> CommonOptions::Overrides() const {
  std::vector<Override> result;
  for (const auto& s : sets) result.push_back(ParseOverride(s));
  if (seed) {
    Override o;
    o.key = "seed";
    o.value = YAML::Node(std::to_string(*seed));
    o.origin = "--seed " + std::to_string(*seed);
    result.push_back(o);
  }
  return result;
}

std::string CommonOptions::OutDir(const std::string& name) const {
  if (!out.empty()) return out;
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + name + "-" + buf;
}

void AddCommonOptions(CLI::App* sub, CommonOptions* o, unsigned which) {
  if (which & kOptOut)
    sub->add_option("--out", o->out,
                    "Output folder, created if missing (default: runs/<subcommand>-<timestamp>)");
  if (which & kOptSet)
    sub->add_option("--set", o->sets,
                    "Override a config key after the file is read: dotted.key=value, the value "
                    "parsed as YAML (e.g. --set controller.dynamic.k4=2 --set "
                    "robot.torque_limit=.inf); repeatable; the keys are in docs/config.md")
        ->take_all();
  if (which & kOptSeed)
    sub->add_option("--seed", o->seed, "Random seed (overrides the config's `seed`)")
        ->type_name("INT")
        ->check(CLI::Validator(  // an unsigned read would wrap -1 around
            [](std::string& s) {
              std::uint64_t v = 0;
              const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
              return ec == std::errc() && end == s.data() + s.size() && !s.empty()
                         ? std::string()
                         : "expected a whole number in [0, 2^64), found '" + s + "'";
            },
            ""));
  sub->add_flag_callback(
      "-q,--quiet", [o] { o->verbosity = -1; }, "Print only errors");
  sub->add_flag_callback(
      "-v,--verbose", [o] { o->verbosity = 1; }, "Print more detail");
}

void AddThreadsOption(CLI::App* sub, int* threads) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  sub->add_option("--threads", *threads,
                  "Worker threads (default 0: one per core, " + std::to_string(hw) + " here)")
      ->type_name("INT");
}

SimConfig LoadConfigWithOptions(const std::string& path, const CommonOptions& o) {
  return LoadSimConfig(path, o.Overrides());
}

}  // namespace biotrack::app
