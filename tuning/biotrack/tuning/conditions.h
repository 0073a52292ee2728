#pragma once
// User conditions of a tuning problem (docs/config.md, constraints.conditions), e.g.
// "k4*B4 > 1.2*delta4", parsed and evaluated by muparser (kept out of this header).
//
// For the optimizer a condition must be a number, not a truth value, so the comparison
// operators evaluate to their signed slack: a > b and a >= b give a - b, a < b and a <= b give
// b - a; && gives min, || gives max. A condition holds when its value is > 0 (the optimizer
// keeps a small positive slack, so >= and > are treated alike). Arithmetic, ^, the functions of
// muparser (sin, sqrt, min, max, abs, ...) work as usual. Variables: the gains' symbols of the
// parameter table (runtime/parameter_table.h: k1, ..., A4, B4, D4, ..., phi5) and the
// disturbance bounds delta4, delta5.

#include <memory>
#include <string>
#include <vector>

namespace biotrack::tuning {

/// The variable names a condition may use, in the order Evaluate takes their values.
const std::vector<std::string>& ConditionVariables();

class ConditionSet {
 public:
  ConditionSet();
  ~ConditionSet();
  ConditionSet(const ConditionSet&) = delete;
  ConditionSet& operator=(const ConditionSet&) = delete;

  /// Compiles one expression; throws InputError("<where>: ...") naming muparser's complaint.
  void Add(const std::string& expression, const std::string& where);
  int size() const;
  /// The slack of condition i for the variable values (ConditionVariables() order). Safe to call
  /// from several threads at once (the calls take turns).
  double Slack(int i, const std::vector<double>& values) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace biotrack::tuning
