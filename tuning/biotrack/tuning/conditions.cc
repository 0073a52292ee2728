#include "biotrack/tuning/conditions.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <muParser.h>

#include "biotrack/core/error.h"
#include "biotrack/tuning/internal/gains.h"

namespace biotrack::tuning {

namespace {
double Plus(double a, double b) { return a + b; }
double Sub(double a, double b) { return a - b; }
double Mul(double a, double b) { return a * b; }
double Div(double a, double b) { return a / b; }
double Pow(double a, double b) { return std::pow(a, b); }
double Greater(double a, double b) { return a - b; }
double Less(double a, double b) { return b - a; }
double And(double a, double b) { return std::min(a, b); }
double Or(double a, double b) { return std::max(a, b); }
// Whether a comparison takes the value of another comparison as an operand: "1 < k4 < 1.8" reads
// as (1 < k4) < 1.8, a slack compared with a number, which is not what it says. Within each
// operand of && and || (and each function argument), at one level of parentheses, at most one
// comparison may appear, counting a parenthesised part that holds one as one.
bool ChainsComparisons(const std::string& e) {
  struct Level {
    int in_segment = 0;  // comparisons (and groups holding one) in the current operand
    bool any = false;    // this group holds a comparison
  };
  std::vector<Level> stack(1);
  for (size_t i = 0; i < e.size(); ++i) {
    const char c = e[i];
    const char next = i + 1 < e.size() ? e[i + 1] : '\0';
    if (c == '(') {
      stack.emplace_back();
    } else if (c == ')') {
      if (stack.size() == 1) return false;  // unbalanced: muparser names it
      const bool any = stack.back().any;
      stack.pop_back();
      if (any && ++stack.back().in_segment > 1) return true;
      stack.back().any = stack.back().any || any;
    } else if ((c == '&' && next == '&') || (c == '|' && next == '|')) {
      stack.back().in_segment = 0;
      ++i;
    } else if (c == ',') {
      stack.back().in_segment = 0;
    } else if (c == '<' || c == '>') {
      if (next == '=') ++i;
      stack.back().any = true;
      if (++stack.back().in_segment > 1) return true;
    }
  }
  return false;
}
}  // namespace

const std::vector<std::string>& ConditionVariables() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (int s = 0; s < kNumGainSlots; ++s) v.push_back(GainSymbol(s));
    v.push_back("delta4");
    v.push_back("delta5");
    return v;
  }();
  return names;
}

struct ConditionSet::Impl {
  struct Entry {
    std::unique_ptr<mu::Parser> parser;
  };
  std::vector<Entry> entries;
  // The parsers read the variables from `values` and evaluate on their own stacks: Slack, though
  // const, writes both, so one call at a time (evaluators on several threads share a problem).
  mutable std::mutex mu;
  mutable std::vector<double> values = std::vector<double>(ConditionVariables().size(), 1.0);
};

ConditionSet::ConditionSet() : impl_(std::make_unique<Impl>()) {}
ConditionSet::~ConditionSet() = default;

void ConditionSet::Add(const std::string& expression, const std::string& where) {
  Impl::Entry e;
  e.parser = std::make_unique<mu::Parser>();
  mu::Parser& p = *e.parser;
  try {
    // Replace the built-in binary operators by the slack-valued set (see the header).
    p.EnableBuiltInOprt(false);
    p.DefineOprt("+", Plus, mu::prADD_SUB);
    p.DefineOprt("-", Sub, mu::prADD_SUB);
    p.DefineOprt("*", Mul, mu::prMUL_DIV);
    p.DefineOprt("/", Div, mu::prMUL_DIV);
    p.DefineOprt("^", Pow, mu::prPOW, mu::oaRIGHT);
    p.DefineOprt(">=", Greater, mu::prCMP);
    p.DefineOprt("<=", Less, mu::prCMP);
    p.DefineOprt(">", Greater, mu::prCMP);
    p.DefineOprt("<", Less, mu::prCMP);
    p.DefineOprt("&&", And, mu::prLAND);
    p.DefineOprt("||", Or, mu::prLOR);
    const std::vector<std::string>& names = ConditionVariables();
    for (size_t i = 0; i < names.size(); ++i) p.DefineVar(names[i], &impl_->values[i]);
    p.SetExpr(expression);
    p.Eval();  // parses now, so a bad expression fails at load time
    // Without a comparison the value is not a slack and "holds" means nothing; a comma would
    // make several results of which only the last counts.
    if (p.GetNumResults() != 1)
      throw InputError(where + ": the condition '" + expression +
                       "' has several comma-separated parts; expected one comparison per entry");
    if (ChainsComparisons(expression))
      throw InputError(where + ": the condition '" + expression +
                       "' chains comparisons, which would compare a comparison's slack with a "
                       "number; write each comparison once, joined by &&, e.g. "
                       "\"k4 > 1 && k4 < 1.8\"");
    if (expression.find_first_of("<>") == std::string::npos)
      throw InputError(where + ": the condition '" + expression +
                       "' has no comparison; expected one such as \"k4*B4 > 1.2*delta4\"");
  } catch (const mu::Parser::exception_type& ex) {
    std::string vars;
    for (const auto& n : ConditionVariables()) vars += (vars.empty() ? "" : ", ") + n;
    throw InputError(where + ": cannot read the condition '" + expression + "': " + ex.GetMsg() +
                     " (the variables are " + vars + ")");
  }
  impl_->entries.push_back(std::move(e));
}

int ConditionSet::size() const { return static_cast<int>(impl_->entries.size()); }

double ConditionSet::Slack(int i, const std::vector<double>& values) const {
  const std::lock_guard<std::mutex> lock(impl_->mu);
  std::copy(values.begin(), values.end(), impl_->values.begin());
  try {
    return impl_->entries[static_cast<size_t>(i)].parser->Eval();
  } catch (const mu::Parser::exception_type&) {
    return std::nan("");
  }
}

}  // namespace biotrack::tuning
