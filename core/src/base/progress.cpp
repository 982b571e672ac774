#include "ibl/progress.h"

#include <algorithm>

#include "ibl/error.h"

namespace ibl {

ProgressTracker::ProgressTracker(const ProgressFn& fn, long long total_units)
    : fn_(fn), total_(std::max(1LL, total_units)), step_(std::max(1LL, total_ / 200)) {
  next_report_.store(step_);
}

bool ProgressTracker::advance(long long units) {
  if (cancelled()) return false;
  const long long done = done_.fetch_add(units, std::memory_order_relaxed) + units;
  if (!fn_ || done < next_report_.load(std::memory_order_relaxed)) return true;
  // Only one thread reports at a time; the others carry on without waiting.
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return true;
  // The count read again under the lock: a thread that added earlier but took the lock later
  // would otherwise report its older, smaller count after a newer one (the progress went
  // back, 0.3008 then 0.2953, in Prefilter.CancelDuringTheCheck under load).
  const long long now = std::max(done, done_.load(std::memory_order_relaxed));
  next_report_.store(now + step_, std::memory_order_relaxed);
  const double fraction = std::min(1.0, static_cast<double>(now) / static_cast<double>(total_));
  if (!fn_(fraction)) {
    cancelled_.store(true);
    return false;
  }
  return true;
}

void ProgressTracker::throw_if_cancelled() const {
  if (cancelled()) throw Error(ErrorCode::kCancelled, "cancelled by the progress callback");
}

void ProgressTracker::finish() {
  throw_if_cancelled();
  if (fn_ && !fn_(1.0)) {
    cancelled_.store(true);
    throw_if_cancelled();
  }
}

}  // namespace ibl
