#include "gnss/range_gate.h"

#include <algorithm>
#include <cmath>

namespace pgloc {

bool RangeGateOptions::IsValid(std::string* error) const {
  using R = RangeGateRanges;
  std::string why;
  if (!CheckRange("gate chi2", chi2, R::chi2, &why) ||
      !CheckRange("gate position_sigma_m", position_sigma_m,
                  R::position_sigma_m, &why) ||
      !CheckRange("gate hold_s", hold_s, R::hold_s, &why) ||
      !CheckRange("gate min_accept_fraction", min_accept_fraction,
                  R::min_accept_fraction, &why)) {
    if (error) *error = why;
    return false;
  }
  return true;
}

RangeGate::RangeGate(const RangeGateOptions& options) : o_(options) {}

namespace {

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double hi = v[mid];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + mid));
}

}  // namespace

std::vector<bool> RangeGate::Decide(double t_s,
                                    const std::vector<RangeGateInput>& ranges,
                                    double position_sigma_m) {
  const size_t n = ranges.size();
  std::vector<bool> accept(n, true);
  q_.assign(n, 0.0);
  counts_.ranges += static_cast<long>(n);
  if (!o_.enabled || n == 0) return accept;
  // The common offset of each system whose clock is not predicted.
  std::map<int, std::vector<double>> raw;
  for (const RangeGateInput& r : ranges)
    if (!r.clock_predicted) raw[r.system].push_back(r.innovation_m);
  std::map<int, double> offset;
  for (const auto& [s, v] : raw) offset[s] = MedianOf(v);
  std::vector<bool> pass(n);
  size_t passing = 0;
  for (size_t i = 0; i < n; ++i) {
    const RangeGateInput& r = ranges[i];
    const double nu =
        r.innovation_m - (r.clock_predicted ? 0.0 : offset[r.system]);
    const double gp = r.horizontal_gain * position_sigma_m;
    const double var =
        r.los_sigma_m * r.los_sigma_m + gp * gp +
        (r.clock_predicted ? r.clock_sigma_m * r.clock_sigma_m : 0.0);
    q_[i] = nu * nu / var;
    pass[i] = q_[i] <= o_.chi2;
    passing += pass[i];
  }
  if (static_cast<double>(passing) <
      o_.min_accept_fraction * static_cast<double>(n)) {
    ++counts_.fallbacks;
    return accept;
  }
  for (size_t i = 0; i < n; ++i) {
    SatelliteState& s = sats_[{ranges[i].system, ranges[i].sat_id}];
    if (!pass[i]) {
      s.suspect = true;
      s.consistent = false;
      accept[i] = false;
      ++counts_.rejected;
      continue;
    }
    if (!s.suspect) continue;
    if (!s.consistent) {
      s.consistent = true;
      s.consistent_since_s = t_s;
    }
    if (t_s - s.consistent_since_s >= o_.hold_s) {
      s.suspect = false;
    } else {
      accept[i] = false;
      ++counts_.held;
    }
  }
  return accept;
}

}  // namespace pgloc
