#include "depict/touch/slot_state_machine.h"

#include <stdexcept>
#include <string>

namespace depict::touch {

const char* to_string(TouchPhase phase) {
  switch (phase) {
    case TouchPhase::down: return "down";
    case TouchPhase::move: return "move";
    case TouchPhase::stationary: return "stationary";
    case TouchPhase::up: return "up";
  }
  return "unknown";
}

SlotStateMachine::SlotStateMachine(const TouchDeviceInfo& device)
    : x_axis_(device.x),
      y_axis_(device.y),
      pressure_axis_(device.pressure),
      touch_major_axis_(device.touch_major) {
  if (device.slots < 1) {
    throw std::invalid_argument("SlotStateMachine: the device must have at least one slot, got " +
                                std::to_string(device.slots));
  }
  if (device.x.maximum <= device.x.minimum || device.y.maximum <= device.y.minimum) {
    throw std::invalid_argument("SlotStateMachine: empty position range (x " +
                                std::to_string(device.x.minimum) + ".." +
                                std::to_string(device.x.maximum) + ", y " +
                                std::to_string(device.y.minimum) + ".." +
                                std::to_string(device.y.maximum) + ")");
  }
  slots_.resize(static_cast<std::size_t>(device.slots));
}

std::optional<TouchFrame> SlotStateMachine::feed(const InputEvent& event) {
  return apply(event, false);
}

std::optional<TouchFrame> SlotStateMachine::feed_sync(const InputEvent& event) {
  return apply(event, true);
}

std::size_t SlotStateMachine::live_contacts() const {
  std::size_t n = 0;
  for (const Slot& s : slots_) n += s.contact_id != 0 ? 1 : 0;
  return n;
}

std::optional<TouchFrame> SlotStateMachine::apply(const InputEvent& event, bool from_sync) {
  ++stats_.events;
  if (from_sync) {
    discarding_ = false;  // contract step 3: the resync replaces the lost frame
  } else if (discarding_) {
    // Contract step 2: the rest of the frame the SYN_DROPPED cut short.
    ++stats_.discarded_events;
    if (event.type == EV_SYN && event.code == SYN_REPORT) discarding_ = false;
    return std::nullopt;
  }

  if (event.type == EV_SYN) {
    if (event.code == SYN_DROPPED && !from_sync) {
      ++stats_.drops;
      discarding_ = true;  // contract step 1: pending changes are kept
      return std::nullopt;
    }
    if (event.code != SYN_REPORT) return std::nullopt;
    TouchFrame frame = close_frame(event.time_us);
    bool any_change = false;
    for (const TouchContact& c : frame.contacts) any_change |= c.phase != TouchPhase::stationary;
    if (!from_sync && !any_change) return std::nullopt;
    frame.resynced = from_sync;
    frame.sequence = next_sequence_++;
    ++stats_.frames;
    return frame;
  }

  if (event.type != EV_ABS || event.code < ABS_MT_SLOT || event.code > ABS_MAX) {
    return std::nullopt;
  }
  if (event.code == ABS_MT_SLOT) {
    const bool valid = event.value >= 0 && event.value < static_cast<int>(slots_.size());
    current_slot_ = valid ? event.value : -1;
    if (!valid) ++stats_.invalid_slot_events;
    return std::nullopt;
  }
  if (current_slot_ < 0) {
    ++stats_.invalid_slot_events;
    return std::nullopt;
  }

  Slot& slot = slots_[static_cast<std::size_t>(current_slot_)];
  auto set = [&slot](int& field, int value) {
    if (field == value) return;
    field = value;
    // Axis values of a slot without a contact are kept for the next
    // contact but create none (contract step 4).
    if (slot.contact_id != 0) slot.changed = true;
  };
  switch (event.code) {
    case ABS_MT_TRACKING_ID:
      if (event.value < 0) {
        if (slot.contact_id != 0) end_contact(current_slot_);
        slot.tracking_id = -1;
      } else if (slot.contact_id == 0 || slot.tracking_id != event.value) {
        if (slot.contact_id != 0) end_contact(current_slot_);
        slot.tracking_id = event.value;
        slot.contact_id = next_contact_id_++;
        slot.began = true;
      }
      break;
    case ABS_MT_POSITION_X: set(slot.x, event.value); break;
    case ABS_MT_POSITION_Y: set(slot.y, event.value); break;
    case ABS_MT_PRESSURE: set(slot.pressure, event.value); break;
    case ABS_MT_TOUCH_MAJOR: set(slot.touch_major, event.value); break;
    default: break;
  }
  return std::nullopt;
}

void SlotStateMachine::end_contact(int slot_index) {
  Slot& slot = slots_[static_cast<std::size_t>(slot_index)];
  ended_.push_back(make_contact(slot, slot_index, TouchPhase::up));
  slot.contact_id = 0;
  slot.began = false;
  slot.changed = false;
}

TouchContact SlotStateMachine::make_contact(const Slot& slot, int slot_index,
                                            TouchPhase phase) const {
  TouchContact c;
  c.id = slot.contact_id;
  c.slot = slot_index;
  c.tracking_id = slot.tracking_id;
  c.phase = phase;
  c.x = x_axis_.normalize(slot.x);
  c.y = y_axis_.normalize(slot.y);
  if (pressure_axis_) c.pressure = pressure_axis_->normalize(slot.pressure);
  if (touch_major_axis_) c.touch_major = touch_major_axis_->normalize(slot.touch_major);
  c.raw_x = slot.x;
  c.raw_y = slot.y;
  return c;
}

TouchFrame SlotStateMachine::close_frame(std::int64_t time_us) {
  TouchFrame frame;
  frame.time_us = time_us;
  frame.contacts.reserve(ended_.size() + slots_.size());
  // ended_ is in the order contacts ended; merge it by slot with the live
  // contacts so that the frame is ordered by slot, ended before live.
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    for (std::size_t k = 0; k < ended_.size(); ++k) {
      if (ended_[k].slot == static_cast<int>(i)) frame.contacts.push_back(ended_[k]);
    }
    Slot& slot = slots_[i];
    if (slot.contact_id != 0) {
      const TouchPhase phase = slot.began     ? TouchPhase::down
                               : slot.changed ? TouchPhase::move
                                              : TouchPhase::stationary;
      frame.contacts.push_back(make_contact(slot, static_cast<int>(i), phase));
    }
    slot.began = false;
    slot.changed = false;
  }
  ended_.clear();
  return frame;
}

TouchFrame SlotStateMachine::lift_all(std::int64_t time_us) {
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (slots_[i].contact_id != 0) end_contact(static_cast<int>(i));
  }
  TouchFrame frame = close_frame(time_us);
  frame.final = true;
  frame.sequence = next_sequence_++;
  ++stats_.frames;
  discarding_ = false;
  return frame;
}

}  // namespace depict::touch
