#include "depict/common/cancellation.h"

#include <algorithm>
#include <cmath>

namespace depict {

Cancelled::Cancelled() : std::runtime_error("cancelled") {}

void CancelToken::set_progress(double fraction) noexcept {
  if (std::isnan(fraction)) return;
  progress_.store(std::clamp(fraction, 0.0, 1.0), std::memory_order_relaxed);
}

void CancelToken::reset() noexcept {
  cancelled_.store(false, std::memory_order_relaxed);
  progress_.store(0.0, std::memory_order_relaxed);
}

}  // namespace depict
