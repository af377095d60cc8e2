#include "depict/touch/live_constraint_tracker.h"

namespace depict::touch {

const char* to_string(ConstraintEventKind kind) {
  switch (kind) {
    case ConstraintEventKind::add: return "add";
    case ConstraintEventKind::move: return "move";
    case ConstraintEventKind::pin: return "pin";
  }
  return "unknown";
}

LiveConstraintTracker::LiveConstraintTracker(std::size_t max_live, int first_id)
    : max_live_(max_live), next_id_(first_id) {}

std::optional<int> LiveConstraintTracker::constraint_of(std::uint64_t contact_id) const {
  const auto it = live_.find(contact_id);
  if (it == live_.end()) return std::nullopt;
  return it->second;
}

std::vector<ConstraintEvent> LiveConstraintTracker::apply(const TouchFrame& frame) {
  std::vector<ConstraintEvent> events;
  auto emit = [&](ConstraintEventKind kind, int id, const TouchContact& c) {
    ConstraintEvent e;
    e.kind = kind;
    e.constraint_id = id;
    e.contact_id = c.id;
    e.x = c.x;
    e.y = c.y;
    e.pressure = c.pressure;
    e.time_us = frame.time_us;
    events.push_back(e);
  };
  for (const TouchContact& c : frame.contacts) {
    if (ignored_.count(c.id) != 0) {
      if (c.phase == TouchPhase::up) ignored_.erase(c.id);
      continue;
    }
    auto it = live_.find(c.id);
    if (it == live_.end()) {
      // First sight, whatever the phase: frames may have been lost.
      if (live_.size() >= max_live_) {
        if (c.phase != TouchPhase::up) ignored_.insert(c.id);
        continue;
      }
      it = live_.emplace(c.id, next_id_++).first;
      emit(ConstraintEventKind::add, it->second, c);
    } else if (c.phase == TouchPhase::move) {
      emit(ConstraintEventKind::move, it->second, c);
    }
    if (c.phase == TouchPhase::up) {
      // §1.3: a released live constraint converts into a pushpin.
      emit(ConstraintEventKind::pin, it->second, c);
      live_.erase(it);
    }
  }
  return events;
}

}  // namespace depict::touch
