// biotrack evaluate PROBLEM --params JSON [--gradient]: one evaluation of a tuning problem as a
// JSON object on stdout, for outside optimizers (docs/config.md).

#include <cstdio>

#include "biotrack/tuning/evaluator.h"
#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/report.h"
#include "common.h"

namespace biotrack::app {

namespace {
struct EvaluateArgs {
  std::string problem;
  std::string params = "{}";
  bool gradient = false;
  int threads = 0;
  CommonOptions common;
};
}  // namespace

void RegisterEvaluate(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* sub = root.add_subcommand(
      "evaluate",
      "Score one parameter set of a tuning problem: prints {\"cost\", \"constraints\", "
      "\"feasible\", \"gradient\"} as one JSON object on stdout.");
  sub->add_option("problem", args->problem, "Tuning problem (YAML); see configs/tune/")->required();
  sub->add_option("--params", args->params,
                  "JSON object {\"dotted.key\": value} of the problem's parameters; unnamed "
                  "ones keep the base config's values");
  sub->add_flag("--gradient", args->gradient,
                "Add dJ/dparameter from CVODES forward sensitivities (continuous mode)");
  AddThreadsOption(sub, &args->threads);
  AddCommonOptions(sub, &args->common, kOptSet | kOptSeed);  // prints JSON, writes nothing
  sub->footer(
      "Example:\n  biotrack evaluate configs/tune/paper.yaml --params "
      "'{\"controller.dynamic.k4\": 1.2}' --gradient\n"
      "Exit codes: 0 ok (even when infeasible: see \"feasible\"), 1 bad problem or params.");
  commands->push_back({sub, [args]() {
                         std::vector<Override> ov = args->common.Overrides();
                         tuning::TuningProblem p = tuning::LoadTuningProblem(args->problem, ov);
                         if (args->common.seed) p.optimizer.seed = *args->common.seed;
                         const std::vector<double> x = tuning::ParametersFromJson(p, args->params);
                         tuning::Evaluator ev(p, ResolveThreads(args->threads));
                         const tuning::Evaluation e = ev.Evaluate(x, args->gradient);
                         std::printf("%s\n", tuning::EvaluationJson(p, e).c_str());
                         return kExitOk;
                       }});
}

}  // namespace biotrack::app
