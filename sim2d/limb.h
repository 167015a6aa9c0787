#pragma once
/// The limb as the tracking task sees it: three motor-driven joints (J1 hip, J2 knee, J3 ankle),
/// commanded by a joint speed (the host's velocity law builds the motors' command from it, as for
/// the DQN) or by a whole joint reference (position, speed and feed-forward torque, as the IK
/// baseline sends). Both the Box2D limb (`SimLimb`) and the real limb on the CAN bus
/// (`hw::CanLimb`) implement it.
///
/// Frames and signs (docs/design.md §3): W is the rig frame, origin on the ground line below the
/// hip, x forward, y up. q1 is link 1's angle from straight down, q2 and q3 each link's angle
/// relative to the link above, all counter-clockwise positive; torques are counter-clockwise
/// positive, the torque the motor applies to the link below it.

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

namespace sim2d {

inline constexpr int kNumJoints = 3;
using JointVector = Eigen::Vector3d;

/// What each link touches this control step (index 0 = link 1 thigh, 1 = link 2 shank, 2 = link 3
/// foot).
struct Contacts {
  std::array<bool, kNumJoints> ground{};  ///< link i touches the ground edge
  std::array<bool, kNumJoints> ramp{};    ///< link i touches the ramp
  bool self = false;                      ///< two non-adjacent links (1 and 3) touch
};

/// Why the limb is in an illegal configuration (docs/design.md §3, "Interference").
enum class Interference {
  kNone,
  kLinkOnTerrain,  ///< a link other than the foot touches the ground or the ramp
  kSelfContact,    ///< links 1 and 3 touch
  kJointLimit,     ///< a joint is at its limit
  kNotFinite,      ///< a NaN or infinity in the state
};
inline constexpr int kNumInterferences = static_cast<int>(Interference::kNotFinite) + 1;

const char* ToString(Interference interference);

/// What the limb's sensors report: the motors' replies, as quantised and noisy as they come. The
/// policy and the controllers act on it; the metrics judge the true state. On the real limb the
/// two are the same (the replies are all there is).
struct Measurement {
  JointVector q_rad = JointVector::Zero();                 ///< joint angles, rad
  JointVector omega_rad_s = JointVector::Zero();           ///< joint speeds, rad/s
  Eigen::Vector2d endpoint_W_m = Eigen::Vector2d::Zero();  ///< forward kinematics of q_rad, m
};

/// The limb's state after a control step. All quantities in SI units, W frame.
struct LimbState {
  double t_s = 0.0;                               ///< time since the last Reset, s
  JointVector q_rad = JointVector::Zero();        ///< joint (encoder) angles, rad
  JointVector omega_rad_s = JointVector::Zero();  ///< joint speeds, rad/s
  JointVector tau_nm = JointVector::Zero();  ///< motor torques averaged over the last step, N·m
  /// Hip, knee, ankle and endpoint positions in W, m (by forward kinematics from q).
  /// (Eigen's vectors are not zeroed by `{}`: spelled out so a default state holds no garbage.)
  std::array<Eigen::Vector2d, kNumJoints + 1> p_W_m{
      Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(),
      Eigen::Vector2d::Zero()};
  Contacts contacts;
  std::array<bool, kNumJoints> at_limit{};  ///< joint i is at (within tolerance of) its limit
  Interference interference = Interference::kNone;
  /// What the sensors report of q, ω and the endpoint.
  Measurement measured;

  const Eigen::Vector2d& endpoint_W_m() const { return p_W_m[kNumJoints]; }
  /// Sets `measured` to the state itself (a limb whose readings are the truth).
  void MeasureExactly() { measured = {q_rad, omega_rad_s, endpoint_W_m()}; }
};

/// What a controller that plans the joints' motion itself asks of each motor (docs/design.md §3):
/// the impedance command's position, velocity and feed-forward torque, joint side. The gains stay
/// the motor section's (motor.kp_nm_per_rad, motor.kd_nm_s_per_rad); the limb bounds the position
/// as it bounds the velocity law's reference.
struct JointReference {
  JointVector q_rad = JointVector::Zero();        ///< position reference p_ref, rad
  JointVector omega_rad_s = JointVector::Zero();  ///< velocity reference ω_ref, rad/s
  JointVector tau_ff_nm = JointVector::Zero();    ///< feed-forward torque τ_ff, N·m
};

/// The ramp obstacle's placement: a trapezoid standing on the ground, its base starting at x0_m.
/// Its dimensions come from TerrainConfig.
struct RampPlacement {
  double x0_m = 0.0;  ///< x of the base's rear (smaller-x) corner in W, m
};

class Limb {
 public:
  virtual ~Limb() = default;

  /// Re-poses the limb at q_home (rad), zero speed, and lets it settle; the state's time restarts
  /// at 0.
  /// @throws std::runtime_error if the limb cannot get there (a real limb out of range, say).
  virtual void Reset(const JointVector& q_home_rad) = 0;
  /// Sets the joint speed command (rad/s) held until replaced: the host's velocity law turns it
  /// into the motors' command at every Advance.
  virtual void Command(const JointVector& omega_cmd_rad_s) = 0;
  /// Sets the motors' reference (p_ref, ω_ref and τ_ff of every joint's law) held until replaced
  /// or until Command or Reset; sent as it is but for the limb's bounds (the position within the
  /// joints' limits and the windup band, the speed within the velocity limit).
  virtual void CommandReference(const JointReference& reference) = 0;
  /// Advances one control step (control_period_s) under the current command.
  virtual void Advance() = 0;
  virtual const LimbState& state() const = 0;
  /// The control period, s.
  virtual double control_period_s() const = 0;
  /// Places the ramp obstacle (nullopt removes it). A real limb only records where it is.
  virtual void PlaceRamp(std::optional<RampPlacement> ramp) = 0;
};

}  // namespace sim2d
