#pragma once
/// Internal to hw: the bookkeeping every CAN transport shares (counters, bus state, last error and
/// name), so that the memory, UDP and SocketCAN buses count and follow the bus state alike.

#include <string>
#include <utility>

#include "hw/can_bus.h"

namespace hw::internal {

class CanBusBase : public CanBus {
 public:
  BusState state() const override { return state_; }
  const BusCounters& counters() const override { return counters_; }
  const std::string& last_error() const override { return last_error_; }
  const std::string& name() const override { return name_; }

 protected:
  explicit CanBusBase(std::string name = {}) : name_(std::move(name)) {}

  /// Counts `frame` as received and, for an error frame, follows the bus state (NextBusState).
  /// Returns the frame, for Receive to deliver.
  CanFrame Deliver(const CanFrame& frame) {
    ++counters_.frames_received;
    if (frame.error()) {
      ++counters_.error_frames;
      state_ = NextBusState(state_, frame);
    }
    return frame;
  }

  BusCounters counters_;
  std::string last_error_;
  std::string name_;

 private:
  BusState state_ = BusState::kErrorActive;
};

}  // namespace hw::internal
