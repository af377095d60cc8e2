// From touch contacts to live constraints (thesis §1.3, texture deformation
// mode): every finger on the texture is a live constraint the texture
// follows; "once the user stops manipulating a live constraint, it
// converts into a pushpin". The tracker turns a frame sequence into the
// list of constraint events the add-on applies to its texture session:
//
//   contact down              -> add  (a new live constraint at x, y)
//   contact moved             -> move (the live constraint follows)
//   contact up                -> pin  (the live constraint becomes a pushpin)
//
// Robust to frames lost from the reader's queue: the first frame that shows
// a contact adds it whatever its phase (up: add, then pin). At most
// max_live contacts are constraints at once; further fingers are ignored
// for their whole life.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "depict/touch/slot_state_machine.h"

namespace depict::touch {

enum class ConstraintEventKind { add, move, pin };

const char* to_string(ConstraintEventKind kind);

struct ConstraintEvent {
  ConstraintEventKind kind = ConstraintEventKind::add;
  int constraint_id = 0;         // assigned by the tracker, first_id, first_id + 1, ...
  std::uint64_t contact_id = 0;  // TouchContact::id
  double x = 0.0;                // the contact's normalized position
  double y = 0.0;
  std::optional<double> pressure;  // drives the radius of influence (add-on side)
  std::int64_t time_us = 0;        // the frame's time
};

class LiveConstraintTracker {
 public:
  // The thesis table tracked ten fingers.
  static constexpr std::size_t kDefaultMaxLive = 10;

  explicit LiveConstraintTracker(std::size_t max_live = kDefaultMaxLive, int first_id = 0);

  // Events for one frame, in the frame's contact order. Stationary
  // contacts produce nothing.
  std::vector<ConstraintEvent> apply(const TouchFrame& frame);

  std::size_t live_count() const { return live_.size(); }
  // The live constraint of a contact that is down, if it has one.
  std::optional<int> constraint_of(std::uint64_t contact_id) const;

 private:
  std::size_t max_live_;
  int next_id_;
  std::unordered_map<std::uint64_t, int> live_;  // contact id -> constraint id
  std::unordered_set<std::uint64_t> ignored_;    // contacts beyond max_live, while down
};

}  // namespace depict::touch
