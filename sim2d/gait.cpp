#include "sim2d/gait.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "base/demand.h"
#include "base/files.h"

namespace sim2d {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Samples of the swing curve from which equal arc-length points are interpolated; the polyline's
// length error falls as 1/n², so 4000 samples put the points within micrometres of equal spacing.
constexpr int kArcLengthSamples = 4000;
constexpr int kMinSwingPoints = 2;
constexpr int kMinStancePoints = 2;
constexpr int kMinFilePoints = 4;
// As many as a generated cycle may have (gait.points_per_cycle); the file is read whole first.
constexpr int kMaxFilePoints = 2000;
constexpr std::uint64_t kMaxPointsFileBytes = std::uint64_t{1} << 20;

/// The swing curve at phase φ ∈ [0, 1] in W, from the rear end of the stride to the front end.
Eigen::Vector2d SwingPoint(const GaitConfig& c, double phi) {
  const double x0 = c.center_x_m - 0.5 * c.stride_m;
  const double ys = c.stance_clearance_m;
  if (c.type == "cycloid") {
    const double a = kTwoPi * phi;
    return {x0 + c.stride_m * (a - std::sin(a)) / kTwoPi,
            ys + c.step_height_m * (1.0 - std::cos(a)) / 2.0};
  }
  GAITLAB_DEMAND(c.type == "ellipse");
  const double a = std::numbers::pi * phi;
  return {c.center_x_m - 0.5 * c.stride_m * std::cos(a), ys + c.step_height_m * std::sin(a)};
}

/// Phases φ of the swing points 1..n (φ_n = 1), equally spaced in φ or in arc length.
std::vector<double> SwingPhases(const GaitConfig& c, int n) {
  std::vector<double> phases(n);
  if (c.spacing == "phase") {
    for (int k = 1; k <= n; ++k) phases[k - 1] = static_cast<double>(k) / n;
    return phases;
  }
  std::vector<double> s(kArcLengthSamples + 1, 0.0);
  Eigen::Vector2d prev = SwingPoint(c, 0.0);
  for (int i = 1; i <= kArcLengthSamples; ++i) {
    const Eigen::Vector2d p = SwingPoint(c, static_cast<double>(i) / kArcLengthSamples);
    s[i] = s[i - 1] + (p - prev).norm();
    prev = p;
  }
  int i = 0;
  for (int k = 1; k <= n; ++k) {
    const double target = s.back() * k / n;
    while (i < kArcLengthSamples && s[i + 1] < target) ++i;
    const double ds = s[std::min(i + 1, kArcLengthSamples)] - s[i];
    const double t = ds > 0 ? std::clamp((target - s[i]) / ds, 0.0, 1.0) : 0.0;
    phases[k - 1] = (i + t) / kArcLengthSamples;
  }
  phases[n - 1] = 1.0;
  return phases;
}

std::vector<GaitPoint> GeneratedCycle(const GaitConfig& c) {
  const int n = c.points_per_cycle;
  const int n_swing = std::clamp(static_cast<int>(std::lround(c.swing_fraction * n)),
                                 kMinSwingPoints, n - kMinStancePoints);
  const int n_stance = n - n_swing;
  std::vector<GaitPoint> points;
  points.reserve(n + 1);
  // Point 0: lift-off at the rear end, reached at the end of the previous stance.
  points.push_back({SwingPoint(c, 0.0), Phase::kStance, 0.0});
  for (double phi : SwingPhases(c, n_swing)) points.push_back({SwingPoint(c, phi), Phase::kSwing});
  // The stance back from the front end (the touch-down point, already in) towards point 0.
  const Eigen::Vector2d front = points.back().p_W_m;
  for (int k = 1; k < n_stance; ++k) {
    points.push_back({Eigen::Vector2d(front.x() - c.stride_m * k / n_stance, c.stance_clearance_m),
                      Phase::kStance});
  }
  return points;
}

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       double* t_out = nullptr) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  if (t_out != nullptr) *t_out = t;
  return (a + t * ab - p).norm();
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

[[noreturn]] void FileError(const std::string& path, int line, const std::string& what) {
  std::ostringstream msg;
  msg << path << ":" << line << ": " << what;
  throw std::runtime_error(msg.str());
}

}  // namespace

const char* ToString(Phase phase) {
  return phase == Phase::kSwing ? "swing" : "stance";
}

// ---------------------------------------------------------------------------------------- Ramp

RampGeometry RampGeometry::FromTerrain(const TerrainConfig& terrain, double x0_m) {
  return {x0_m, terrain.ramp_base_m, terrain.ramp_height_m, terrain.ramp_run_m};
}

std::array<Eigen::Vector2d, 4> RampGeometry::Corners() const {
  return {Eigen::Vector2d(x0_m, 0.0), Eigen::Vector2d(x0_m + base_m, 0.0),
          Eigen::Vector2d(x0_m + base_m - run_m, height_m),
          Eigen::Vector2d(x0_m + run_m, height_m)};
}

double RampGeometry::SurfaceHeight(double x) const {
  if (x <= x0_m || x >= x0_m + base_m) return 0.0;
  if (x < x0_m + run_m) return height_m * (x - x0_m) / run_m;
  if (x > x0_m + base_m - run_m) return height_m * (x0_m + base_m - x) / run_m;
  return height_m;
}

double RampGeometry::ClearanceHeight(double x, double c) const {
  if (c <= 0.0) return SurfaceHeight(x);
  // The surface as five straight pieces; on each, s(u) + sqrt(c² − (u − x)²) is concave in u, so
  // its maximum over the piece is at the unconstrained optimum u* = x + m·c/√(1 + m²), clamped.
  const double inf = std::numeric_limits<double>::infinity();
  const double slope = height_m / run_m;
  struct Piece {
    double a, b, y_a, m;
  };
  const std::array<Piece, 5> pieces{{
      {-inf, x0_m, 0.0, 0.0},
      {x0_m, x0_m + run_m, 0.0, slope},
      {x0_m + run_m, x0_m + base_m - run_m, height_m, 0.0},
      {x0_m + base_m - run_m, x0_m + base_m, height_m, -slope},
      {x0_m + base_m, inf, 0.0, 0.0},
  }};
  double best = c;  // the ground alone
  for (const Piece& p : pieces) {
    const double lo = std::max(p.a, x - c);
    const double hi = std::min(p.b, x + c);
    if (lo > hi) continue;
    const double u = std::clamp(x + p.m * c / std::sqrt(1.0 + p.m * p.m), lo, hi);
    const double s = std::isfinite(p.a) ? p.y_a + p.m * (u - p.a) : p.y_a;
    const double dx = u - x;
    best = std::max(best, s + std::sqrt(std::max(0.0, c * c - dx * dx)));
  }
  return best;
}

double RampGeometry::DistanceToSurface(const Eigen::Vector2d& p) const {
  if (p.y() <= SurfaceHeight(p.x())) return 0.0;
  const auto k = Corners();
  // Ground on either side of the ramp, as half-lines.
  double d = p.x() <= x0_m ? p.y() : (p - k[0]).norm();
  d = std::min(d, p.x() >= x0_m + base_m ? p.y() : (p - k[1]).norm());
  d = std::min(d, SegmentDistance(p, k[0], k[3]));
  d = std::min(d, SegmentDistance(p, k[3], k[2]));
  d = std::min(d, SegmentDistance(p, k[2], k[1]));
  return d;
}

double RampGeometry::DistanceToRamp(const Eigen::Vector2d& p) const {
  if (p.y() >= 0.0 && p.x() >= x0_m && p.x() <= x0_m + base_m && p.y() <= SurfaceHeight(p.x())) {
    return 0.0;
  }
  const auto k = Corners();
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) d = std::min(d, SegmentDistance(p, k[i], k[(i + 1) % 4]));
  return d;
}

// ---------------------------------------------------------------------------------------- Path

GaitPath::GaitPath(std::vector<Eigen::Vector2d> points) : points_(std::move(points)) {
  GAITLAB_DEMAND(!points_.empty());
  cumulative_m_.resize(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    cumulative_m_[i] = cumulative_m_[i - 1] + (points_[i] - points_[i - 1]).norm();
  }
}

GaitPath GaitPath::FromPoints(const std::vector<GaitPoint>& points) {
  std::vector<Eigen::Vector2d> p;
  p.reserve(points.size());
  for (const GaitPoint& g : points) p.push_back(g.p_W_m);
  return GaitPath(std::move(p));
}

std::pair<int, double> GaitPath::Closest(const Eigen::Vector2d& p) const {
  GAITLAB_DEMAND(!points_.empty());
  if (points_.size() == 1) return {0, 0.0};
  double best = std::numeric_limits<double>::infinity();
  std::pair<int, double> result{0, 0.0};
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    double t = 0.0;
    const double d = SegmentDistance(p, points_[i], points_[i + 1], &t);
    if (d < best) {
      best = d;
      result = {static_cast<int>(i), t};
    }
  }
  return result;
}

double GaitPath::Distance(const Eigen::Vector2d& p) const {
  if (points_.size() == 1) return (p - points_[0]).norm();
  const auto [i, t] = Closest(p);
  return (points_[i] + t * (points_[i + 1] - points_[i]) - p).norm();
}

double GaitPath::ArcLengthOf(const Eigen::Vector2d& p) const {
  if (points_.size() == 1) return 0.0;
  const auto [i, t] = Closest(p);
  return cumulative_m_[i] + t * (cumulative_m_[i + 1] - cumulative_m_[i]);
}

double GaitPath::ArcLengthOf(const Eigen::Vector2d& p, double s_lo, double s_hi) const {
  if (points_.size() == 1) return 0.0;
  s_lo = std::clamp(s_lo, 0.0, length());
  s_hi = std::clamp(s_hi, s_lo, length());
  double best = std::numeric_limits<double>::infinity();
  double best_s = s_lo;
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const double a = cumulative_m_[i], b = cumulative_m_[i + 1];
    if (b < s_lo || a > s_hi) continue;
    // The part of segment i inside [s_lo, s_hi], as parameters along it.
    const double len = b - a;
    const double t_lo = len > 0 ? std::max(0.0, (s_lo - a) / len) : 0.0;
    const double t_hi = len > 0 ? std::min(1.0, (s_hi - a) / len) : 0.0;
    const Eigen::Vector2d ab = points_[i + 1] - points_[i];
    const double len2 = ab.squaredNorm();
    const double t = std::clamp(len2 > 0 ? (p - points_[i]).dot(ab) / len2 : 0.0, t_lo, t_hi);
    const double d = (points_[i] + t * ab - p).norm();
    if (d < best) {
      best = d;
      best_s = a + t * len;
    }
  }
  return best_s;
}

Eigen::Vector2d GaitPath::PointAt(double s) const {
  if (points_.size() == 1) return points_[0];
  s = std::clamp(s, 0.0, length());
  const auto it = std::upper_bound(cumulative_m_.begin(), cumulative_m_.end(), s);
  const int i = std::clamp(static_cast<int>(it - cumulative_m_.begin()) - 1, 0,
                           static_cast<int>(points_.size()) - 2);
  const double len = cumulative_m_[i + 1] - cumulative_m_[i];
  const double t = len > 0 ? (s - cumulative_m_[i]) / len : 0.0;
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

Eigen::Vector2d GaitPath::TangentAt(double s) const {
  if (points_.size() == 1) return Eigen::Vector2d::Zero();
  s = std::clamp(s, 0.0, length());
  const auto it = std::upper_bound(cumulative_m_.begin(), cumulative_m_.end(), s);
  int i = std::clamp(static_cast<int>(it - cumulative_m_.begin()) - 1, 0,
                     static_cast<int>(points_.size()) - 2);
  // Skip zero-length segments (repeated points) so the tangent is defined.
  while (i + 2 < static_cast<int>(points_.size()) && cumulative_m_[i + 1] == cumulative_m_[i]) ++i;
  const Eigen::Vector2d d = points_[i + 1] - points_[i];
  const double n = d.norm();
  return n > 0 ? Eigen::Vector2d(d / n) : Eigen::Vector2d::Zero();
}

// ---------------------------------------------------------------------------------------- Gait

void CloseCycle(std::vector<GaitPoint>& points) {
  GAITLAB_DEMAND(!points.empty());
  double offset = 0.0;
  points[0].ground_offset_m = 0.0;
  const std::size_t n = points.size();
  for (std::size_t i = 1; i <= n; ++i) {
    const GaitPoint& prev = points[i - 1];
    const GaitPoint& cur = points[i % n];
    // The stance foot moves back in W while it stands still on the ground: G moves forward by as
    // much. A stance point that lies ahead of the one before adds nothing (no backward travel).
    if (cur.phase == Phase::kStance) offset += std::max(0.0, prev.p_W_m.x() - cur.p_W_m.x());
    if (i < n) points[i].ground_offset_m = offset;
  }
  GaitPoint closing = points[0];
  closing.ground_offset_m = offset;
  points.push_back(closing);
}

std::vector<GaitPoint> ReadGaitPointsFile(const std::string& path) {
  std::istringstream in(base::ReadFileBounded(path, kMaxPointsFileBytes, "gait points file"));
  std::vector<GaitPoint> points;
  std::vector<bool> has_phase;
  std::string line;
  int line_no = 0;
  bool header_allowed = true;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string text = Trim(line);
    if (text.empty() || text[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(text);
    std::string field;
    while (std::getline(ss, field, ',')) fields.push_back(Trim(field));
    const bool numeric_start = !fields.empty() && !fields[0].empty() &&
                               (std::isdigit(static_cast<unsigned char>(fields[0][0])) ||
                                fields[0][0] == '-' || fields[0][0] == '+' || fields[0][0] == '.');
    if (header_allowed && !numeric_start) {
      header_allowed = false;  // one header line, e.g. `x_m,y_m,phase`
      continue;
    }
    header_allowed = false;
    if (fields.size() < 2 || fields.size() > 3) {
      FileError(path, line_no, "expected 'x,y' or 'x,y,phase', got '" + text + "'");
    }
    Eigen::Vector2d p;
    for (int k = 0; k < 2; ++k) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(fields[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != fields[k].size() || !std::isfinite(v)) {
        FileError(path, line_no,
                  std::string(k == 0 ? "x" : "y") + " is not a number: '" + fields[k] + "'");
      }
      p[k] = v;
    }
    if (p.y() < 0.0) FileError(path, line_no, "y is below the ground (y < 0)");
    GaitPoint g;
    g.p_W_m = p;
    const bool phase_given = fields.size() == 3;
    if (phase_given) {
      if (fields[2] == "swing") {
        g.phase = Phase::kSwing;
      } else if (fields[2] == "stance") {
        g.phase = Phase::kStance;
      } else {
        FileError(path, line_no, "phase must be 'swing' or 'stance', got '" + fields[2] + "'");
      }
    }
    if (!has_phase.empty() && has_phase.front() != phase_given) {
      FileError(path, line_no, "some lines give a phase and some do not");
    }
    has_phase.push_back(phase_given);
    points.push_back(g);
    if (static_cast<int>(points.size()) > kMaxFilePoints) {
      FileError(path, line_no, "more than " + std::to_string(kMaxFilePoints) + " points");
    }
  }
  if (static_cast<int>(points.size()) < kMinFilePoints) {
    FileError(path, line_no,
              "at least 4 points are needed, found " + std::to_string(points.size()));
  }
  if (!has_phase.front()) {
    const std::size_t n = points.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double x_prev = points[(i + n - 1) % n].p_W_m.x();
      points[i].phase = points[i].p_W_m.x() < x_prev ? Phase::kStance : Phase::kSwing;
    }
  }
  return points;
}

Gait::Gait(const GaitConfig& config) : config_(config) {
  base::Check(config_, "gait");
  points_ =
      config_.type == "points" ? ReadGaitPointsFile(config_.points_file) : GeneratedCycle(config_);
  CloseCycle(points_);
  x_min_m_ = std::numeric_limits<double>::infinity();
  x_max_m_ = -std::numeric_limits<double>::infinity();
  for (const GaitPoint& g : points_) {
    x_min_m_ = std::min(x_min_m_, g.p_W_m.x());
    x_max_m_ = std::max(x_max_m_, g.p_W_m.x());
  }
}

void ReplanOverRamp(const std::vector<GaitPoint>& nominal, int first, const RampGeometry& ramp,
                    double clearance, double swing_margin, std::vector<GaitPoint>& plan) {
  GAITLAB_DEMAND(plan.size() == nominal.size());
  GAITLAB_DEMAND(first >= 0 && first <= static_cast<int>(plan.size()));
  // The terrain's lift at x: how much higher than over flat ground a point must be.
  const auto lift = [&](double x) { return ramp.ClearanceHeight(x, clearance) - clearance; };
  // The lift is unimodal in x (it rises over the rear slope, is flat over the top, falls over the
  // front slope), so its maximum over an interval is at the interval's point nearest the top.
  const double top_lo = ramp.x0_m + ramp.run_m;
  const double top_hi = ramp.x0_m + ramp.base_m - ramp.run_m;
  const auto max_lift = [&](double a, double b) {
    if (b < top_lo) return lift(b);
    if (a > top_hi) return lift(a);
    return lift(std::max(a, top_lo));  // [a, b] meets the top
  };
  for (std::size_t i = first; i < plan.size(); ++i) {
    const GaitPoint& g = nominal[i];
    const double x = g.p_W_m.x();
    const double y_lifted =
        g.p_W_m.y() +
        (g.phase == Phase::kStance ? lift(x) : max_lift(x - swing_margin, x + swing_margin));
    plan[i].p_W_m = Eigen::Vector2d(x, std::max(y_lifted, ramp.ClearanceHeight(x, clearance)));
  }
}

}  // namespace sim2d
