#include "graph/pseudorange_builder.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "geo/ecef.h"

namespace pgloc {
namespace {

// False where the local point lies outside the zone's legal range (an
// initial pose far from every fix); the epoch is then left out.
bool LocalToEcef(const UtmProjector& utm, double east_m, double north_m,
                 double height_m, Eigen::Vector3d* ecef_m) {
  double lat = 0.0, lon = 0.0;
  if (!utm.Reverse(Eigen::Vector2d(east_m, north_m), &lat, &lon)) return false;
  *ecef_m = GeodeticToEcef(lat, lon, height_m);
  return true;
}

bool Selected(const Pseudorange& pr, const SppOptions& o) {
  if ((pr.system & o.system_mask) == 0) return false;
  if (o.elevation_mask_deg > 0.0 && std::isfinite(pr.elevation_deg) &&
      pr.elevation_deg < o.elevation_mask_deg)
    return false;
  if (o.min_cn0_dbhz > 0.0 && std::isfinite(pr.cn0_dbhz) &&
      pr.cn0_dbhz < o.min_cn0_dbhz)
    return false;
  return std::isfinite(pr.range_m) && std::isfinite(pr.sat_ecef_m[0]) &&
         std::isfinite(pr.sat_ecef_m[1]) && std::isfinite(pr.sat_ecef_m[2]);
}

}  // namespace

PseudorangeInputs BuildPseudorangeInputs(
    const std::vector<PseudorangeEpoch>& epochs,
    const std::vector<int>& vehicle_of_epoch,
    const std::vector<Pose2>& vehicle_initial,
    const std::vector<double>& height_guess_m, const UtmProjector& utm,
    const SppOptions& spp, double sigma_scale) {
  PseudorangeInputs out;
  for (size_t k = 0; k < epochs.size(); ++k) {
    const int v = vehicle_of_epoch[k];
    if (v < 0 || v >= static_cast<int>(vehicle_initial.size())) continue;
    PseudorangeEpochInputs ep;
    ep.t_s = epochs[k].t_s;
    ep.vehicle = v;
    ep.height_guess_m = height_guess_m[k];
    const Pose2& p = vehicle_initial[v];
    ep.ref_local_m = Eigen::Vector3d(p.x_m, p.y_m, ep.height_guess_m);
    if (!LocalToEcef(utm, p.x_m, p.y_m, ep.height_guess_m, &ep.ref_ecef_m))
      continue;
    // Central differences, 1 m steps: the map's second derivative is
    // ~1 / R_earth, so the error is ~1e-7.
    bool projected = true;
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d lo = ep.ref_local_m, hi = ep.ref_local_m;
      lo(c) -= 1.0;
      hi(c) += 1.0;
      Eigen::Vector3d ecef_hi, ecef_lo;
      projected = projected &&
                  LocalToEcef(utm, hi.x(), hi.y(), hi.z(), &ecef_hi) &&
                  LocalToEcef(utm, lo.x(), lo.y(), lo.z(), &ecef_lo);
      if (projected) ep.ecef_J_local.col(c) = 0.5 * (ecef_hi - ecef_lo);
    }
    if (!projected) continue;
    for (const Pseudorange& pr : epochs[k].ranges) {
      if (!Selected(pr, spp)) continue;
      PseudorangeMeasurement m;
      m.sat_ecef_m = SagnacCorrectedSatellite(
          Eigen::Vector3d(pr.sat_ecef_m[0], pr.sat_ecef_m[1], pr.sat_ecef_m[2]),
          ep.ref_ecef_m);
      m.range_m = pr.range_m;
      m.sigma_m = std::sqrt(PseudorangeVariance(pr, spp)) * sigma_scale;
      m.system = pr.system;
      m.sat_id = pr.sat_id;
      if (!(m.sigma_m > 0.0) || !std::isfinite(m.sigma_m)) continue;
      ep.ranges.push_back(m);
    }
    if (ep.ranges.empty()) continue;
    out.epochs.push_back(std::move(ep));
  }
  return out;
}

std::vector<double> CausalHeightGuess(
    const std::vector<PseudorangeEpoch>& epochs,
    const std::vector<GnssFix>& fixes, int count) {
  std::vector<double> out(epochs.size(), 0.0);
  double first = 0.0;
  for (const GnssFix& f : fixes) {
    if (std::isfinite(f.alt_m)) {
      first = f.alt_m;
      break;
    }
  }
  std::deque<double> recent;
  size_t j = 0;
  for (size_t k = 0; k < epochs.size(); ++k) {
    while (j < fixes.size() && fixes[j].t_s <= epochs[k].t_s) {
      if (std::isfinite(fixes[j].alt_m)) {
        recent.push_back(fixes[j].alt_m);
        if (static_cast<int>(recent.size()) > count) recent.pop_front();
      }
      ++j;
    }
    if (recent.empty()) {
      out[k] = first;
      continue;
    }
    std::vector<double> v(recent.begin(), recent.end());
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    out[k] = v[v.size() / 2];
  }
  return out;
}

}  // namespace pgloc
