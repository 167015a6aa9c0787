#include "sim2d/limb.h"

namespace sim2d {

const char* ToString(Interference interference) {
  switch (interference) {
    case Interference::kNone: return "none";
    case Interference::kLinkOnTerrain: return "link_on_terrain";
    case Interference::kSelfContact: return "self_contact";
    case Interference::kJointLimit: return "joint_limit";
    case Interference::kNotFinite: return "not_finite";
  }
  return "unknown";
}

}  // namespace sim2d
