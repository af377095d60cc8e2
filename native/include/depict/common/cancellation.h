// Long work that can be watched and stopped from another thread.
//
// The caller makes a CancelToken, hands a pointer to the work (a null
// pointer means "not cancellable", the default of every entry point) and,
// from any other thread, reads progress() and calls cancel(). The work
// calls check() at its loop points (a primitive meshed, a ring traced, a
// blend iteration): once cancel() has been called, the next check() throws
// Cancelled, and the work unwinds with nothing half-returned. Every entry
// point that takes a token stays exception safe: its inputs and any object
// it belongs to (a ModelBuilder's cache) are as before the call.
//
// progress() is the fraction of the current piece of work done, in [0, 1];
// each entry point that reports it says what it counts. A token can be
// reused after reset().
#pragma once

#include <atomic>
#include <stdexcept>

namespace depict {

// Thrown by check() once the token is cancelled.
class Cancelled : public std::runtime_error {
 public:
  Cancelled();
};

class CancelToken {
 public:
  CancelToken() = default;
  CancelToken(const CancelToken&) = delete;
  CancelToken& operator=(const CancelToken&) = delete;

  // Any thread; the work stops at its next check().
  void cancel() noexcept { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const noexcept { return cancelled_.load(std::memory_order_relaxed); }
  // Throws Cancelled if cancel() was called.
  void check() const {
    if (cancelled()) throw Cancelled();
  }

  // Written by the work, read by the watcher; clamped to [0, 1].
  void set_progress(double fraction) noexcept;
  double progress() const noexcept { return progress_.load(std::memory_order_relaxed); }

  // Not cancelled, progress 0.
  void reset() noexcept;

 private:
  std::atomic<bool> cancelled_{false};
  std::atomic<double> progress_{0.0};
};

// token->check() for an optional token.
inline void check_cancelled(const CancelToken* token) {
  if (token != nullptr) token->check();
}
// token->set_progress(done / total) for an optional token.
inline void report_progress(CancelToken* token, double done, double total) {
  if (token != nullptr && total > 0.0) token->set_progress(done / total);
}

}  // namespace depict
