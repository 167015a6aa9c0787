// Fuzz target: an MIT-protocol frame as a motor (command, special) and as the limb (reply) read
// it, over the AK80-9's ranges. Every decoded value must be finite and inside the motor's range.
// A crash, an assert, an exception or an out-of-range value is a bug.

#include <cassert>
#include <cmath>
#include <cstdint>
#include <span>

#include "hw/mit_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const sim2d::MotorRanges model;
  const std::span<const std::uint8_t> bytes(data, size);
  auto inside = [](double x, double lo, double hi) {
    return std::isfinite(x) && x >= lo && x <= hi;
  };
  if (const auto reply = hw::UnpackReply(bytes, model)) {
    assert(size >= hw::kMitReplyLen);
    assert(inside(reply->p_rad, model.p_min_rad, model.p_max_rad));
    assert(inside(reply->v_rad_s, model.v_min_rad_s, model.v_max_rad_s));
    assert(inside(reply->tau_nm, model.t_min_nm, model.t_max_nm));
  } else {
    assert(size < hw::kMitReplyLen);
  }
  if (size == hw::kMitCommandLen && !hw::ClassifySpecial(bytes)) {
    const hw::MitCommand c = hw::UnpackCommand(bytes, model);
    assert(inside(c.p_rad, model.p_min_rad, model.p_max_rad));
    assert(inside(c.v_rad_s, model.v_min_rad_s, model.v_max_rad_s));
    assert(inside(c.kp, model.kp_min, model.kp_max) && inside(c.kd, model.kd_min, model.kd_max));
    assert(inside(c.tau_ff_nm, model.t_min_nm, model.t_max_nm));
    // Packing a decoded command never yields a special frame's bytes.
    assert(!hw::ClassifySpecial(hw::PackCommand(c, model)));
  }
  return 0;
}
