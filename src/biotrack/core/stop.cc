#include "biotrack/core/stop.h"

namespace biotrack {
namespace {
thread_local const std::atomic<bool>* stop_flag = nullptr;
}  // namespace

StopScope::StopScope(const std::atomic<bool>* flag) : previous_(stop_flag) { stop_flag = flag; }
StopScope::~StopScope() { stop_flag = previous_; }

void ThrowIfStopRequested() {
  const std::atomic<bool>* f = stop_flag;
  if (f && f->load(std::memory_order_relaxed)) throw Stopped();
}

}  // namespace biotrack
