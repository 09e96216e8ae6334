#include "frontend/initial_guess.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/angles.h"
#include "frontend/front_end.h"

namespace pgloc {

StatusOr<InitMode> ParseInitMode(const std::string& text) {
  if (text == "odometry") return InitMode::kOdometry;
  if (text == "gnss_anchored" || text == "gnss-anchored")
    return InitMode::kGnssAnchored;
  return InvalidArgumentError("unknown init mode '" + text +
                              "' (expected odometry|gnss_anchored)");
}

std::string InitModeName(InitMode mode) {
  return mode == InitMode::kOdometry ? "odometry" : "gnss_anchored";
}
namespace {

// Rotation from the anchor `a` to the first later anchor at least
// `distance_m` away (in both GNSS and odometry). False if none.
bool CourseRotation(const std::vector<FixRecord>& fixes,
                    const std::vector<int>& anchors, size_t a,
                    const std::vector<Pose2>& dr, double distance_m,
                    double* rotation_rad) {
  const FixRecord& fa = fixes[anchors[a]];
  for (size_t b = a + 1; b < anchors.size(); ++b) {
    const FixRecord& fb = fixes[anchors[b]];
    if (fb.t_s - fa.t_s > kCourseWindowS) return false;
    if (PairRotation(fa, fb, dr, distance_m, rotation_rad)) return true;
  }
  return false;
}

Pose2 Rotated(const Pose2& p, double rotation_rad) {
  return Pose2(0, 0, rotation_rad) * p;
}

}  // namespace

bool PairRotation(const FixRecord& fa, const FixRecord& fb,
                  const std::vector<Pose2>& dr, double distance_m,
                  double* rotation_rad) {
  return PairRotation(CourseFix{fa.t_s, fa.utm_m, dr[fa.vehicle]},
                      CourseFix{fb.t_s, fb.utm_m, dr[fb.vehicle]}, distance_m,
                      rotation_rad);
}

std::vector<int> ConsistentAnchors(const std::vector<FixRecord>& fixes,
                                   const std::vector<Pose2>& dr,
                                   const FrontEndOptions& o) {
  std::vector<int> accepted;
  for (size_t i = 0; i < fixes.size(); ++i)
    if (fixes[i].gate.accepted && fixes[i].vehicle >= 0)
      accepted.push_back(static_cast<int>(i));
  std::vector<int> kept;
  const int n = static_cast<int>(accepted.size());
  for (int a = 0; a < n; ++a) {
    const FixRecord& fa = fixes[accepted[a]];
    int pairs = 0, agree = 0;
    auto check = [&](int b) {
      const FixRecord& fb = fixes[accepted[b]];
      if (std::abs(fb.t_s - fa.t_s) > o.anchor_window_s) return false;
      const double gnss_m = (fb.utm_m - fa.utm_m).norm();
      const double odometry_m =
          (dr[fb.vehicle].Translation() - dr[fa.vehicle].Translation()).norm();
      ++pairs;
      if (std::abs(gnss_m - odometry_m) <=
          o.anchor_tolerance_m + o.anchor_tolerance_fraction * odometry_m)
        ++agree;
      return true;
    };
    for (int k = 1; k <= o.anchor_neighbours && a - k >= 0; ++k)
      if (!check(a - k)) break;
    for (int k = 1; k <= o.anchor_neighbours && a + k < n; ++k)
      if (!check(a + k)) break;
    if (2 * agree >= pairs) kept.push_back(accepted[a]);
  }
  return kept.empty() ? accepted : kept;
}

std::vector<Pose2> InitialGuess(const std::vector<Pose2>& dr,
                                const std::vector<double>& chain_t,
                                const std::vector<FixRecord>& fixes,
                                const std::vector<int>& accepted_anchors,
                                InitMode mode, const FrontEndOptions& o,
                                std::vector<std::string>* warnings) {
  std::vector<int> anchors = accepted_anchors;
  if (anchors.empty()) {
    // Nothing accepted: anchor the dead reckoning at the first fix anyway so
    // the odometry-only output is at least in the right place.
    for (size_t i = 0; i < fixes.size(); ++i)
      if (fixes[i].vehicle >= 0) {
        anchors.push_back(static_cast<int>(i));
        break;
      }
  }
  std::vector<Pose2> out(dr.size());
  if (anchors.empty()) {
    warnings->push_back(
        "no GNSS fix overlaps the odometry: poses are in the "
        "odometry frame, not UTM");
    return dr;
  }
  double rotation = 0.0;
  if (!o.init_heading_from_gnss) {
    rotation = 0.0;
  } else if (!CourseRotation(fixes, anchors, 0, dr, o.init_heading_distance_m,
                             &rotation)) {
    warnings->push_back(
        "start heading could not be taken from the GNSS "
        "course; initialised with heading 0 (east)");
    rotation = -dr[fixes[anchors[0]].vehicle].yaw_rad;
  }
  auto rigid = [&](const FixRecord& f, double rot) {
    const Pose2 r = Rotated(dr[f.vehicle], rot);
    return Pose2(f.utm_m.x() - r.x_m, f.utm_m.y() - r.y_m, rot);
  };
  if (mode == InitMode::kOdometry || anchors.size() < 2) {
    const Pose2 world_T_dr = rigid(fixes[anchors[0]], rotation);
    for (size_t n = 0; n < dr.size(); ++n) out[n] = world_T_dr * dr[n];
    return out;
  }
  // GNSS-anchored: each segment between anchors is dead reckoning rotated
  // by the local GNSS course and stretched so that both ends land on their
  // fixes.
  const FixRecord& first = fixes[anchors.front()];
  const FixRecord& last = fixes[anchors.back()];
  {
    const Pose2 t = rigid(first, rotation);
    for (int n = 0; n <= first.vehicle; ++n) out[n] = t * dr[n];
  }
  for (size_t j = 0; j + 1 < anchors.size(); ++j) {
    const FixRecord& fa = fixes[anchors[j]];
    const FixRecord& fb = fixes[anchors[j + 1]];
    double r;
    if (CourseRotation(fixes, anchors, j, dr, o.init_heading_distance_m, &r))
      rotation = r;
    const Pose2 t = rigid(fa, rotation);
    const Eigen::Vector2d miss = fb.utm_m - (t * dr[fb.vehicle]).Translation();
    const double span = std::max(1e-9, fb.t_s - fa.t_s);
    for (int n = fa.vehicle + 1; n <= fb.vehicle; ++n) {
      // Spread the mismatch along the segment by time (distance may be 0
      // at standstill).
      const double f = std::clamp((chain_t[n] - fa.t_s) / span, 0.0, 1.0);
      Pose2 p = t * dr[n];
      p.x_m += f * miss.x();
      p.y_m += f * miss.y();
      out[n] = p;
    }
  }
  {
    const Pose2 t = rigid(last, rotation);
    for (size_t n = last.vehicle + 1; n < dr.size(); ++n) out[n] = t * dr[n];
  }
  return out;
}

}  // namespace pgloc
