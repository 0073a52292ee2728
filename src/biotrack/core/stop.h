#pragma once
// A stop request for the long work of one thread (Python's Ctrl-C during `verify`): while a
// StopScope is alive on a thread, the loops that take the time (a simulation's output rows, the
// scalar dynamic loop's steps) call ThrowIfStopRequested(), which throws Stopped once the
// scope's flag is set. Without a scope the check is one thread-local read.

#include <atomic>

namespace biotrack {

/// Thrown by ThrowIfStopRequested: the work was stopped on request, its result is to be dropped.
/// Not a std::exception, so that no `catch (const std::exception&)` on the way out takes it for
/// a failed run and carries on with a result.
struct Stopped {
  const char* what() const noexcept { return "stopped on request"; }
};

/// Makes `flag` this thread's stop request until the scope ends (scopes nest).
class StopScope {
 public:
  explicit StopScope(const std::atomic<bool>* flag);
  ~StopScope();
  StopScope(const StopScope&) = delete;
  StopScope& operator=(const StopScope&) = delete;

 private:
  const std::atomic<bool>* previous_;
};

/// Throws Stopped when this thread's StopScope flag is set.
void ThrowIfStopRequested();

}  // namespace biotrack
