#include "vo/motion_estimator.h"

#include <Eigen/Cholesky>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>

namespace pgloc {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// A triangulated match: point in the previous camera, observations in the
// current pair (u_left, v_left, u_right, v_right).
struct Point {
  Eigen::Vector3d x_prev;
  Eigen::Vector4d obs;
};

// Points closer than this in front of the current camera are not projected.
constexpr double kMinDepthM = 1e-3;

Eigen::Matrix3d Skew(const Eigen::Vector3d& p) {
  Eigen::Matrix3d s;
  s << 0.0, -p.z(), p.y(), p.z(), 0.0, -p.x(), -p.y(), p.x(), 0.0;
  return s;
}

Eigen::Matrix3d ExpSo3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

class Projector {
 public:
  explicit Projector(const StereoCalibration& c)
      : fx_(c.fx_px),
        fy_(c.fy_px),
        cx_(c.cx_px),
        cy_(c.cy_px),
        b_(c.baseline_m) {}

  // Predicted observation of p (current camera) in the current pair; false
  // when p is not in front of the camera.
  bool Project(const Eigen::Vector3d& p, Eigen::Vector4d* z) const {
    if (p.z() < kMinDepthM) return false;
    const double iz = 1.0 / p.z();
    const double v = fy_ * p.y() * iz + cy_;
    *z << fx_ * p.x() * iz + cx_, v, fx_ * (p.x() - b_) * iz + cx_, v;
    return true;
  }

  // As Project, plus d z / d p (4x3).
  bool Project(const Eigen::Vector3d& p, Eigen::Vector4d* z,
               Eigen::Matrix<double, 4, 3>* jac) const {
    if (!Project(p, z)) return false;
    const double iz = 1.0 / p.z(), iz2 = iz * iz;
    *jac << fx_ * iz, 0.0, -fx_ * p.x() * iz2,  //
        0.0, fy_ * iz, -fy_ * p.y() * iz2,      //
        fx_ * iz, 0.0, -fx_ * (p.x() - b_) * iz2, 0.0, fy_ * iz,
        -fy_ * p.y() * iz2;
    return true;
  }

  bool Triangulate(const StereoMatch& m, double min_disparity_px,
                   Eigen::Vector3d* x) const {
    const double d = m.prev_left.x() - m.prev_right.x();
    if (!(d >= min_disparity_px)) return false;
    const double z = fx_ * b_ / d;
    *x << (m.prev_left.x() - cx_) * z / fx_, (m.prev_left.y() - cy_) * z / fy_,
        z;
    return true;
  }

 private:
  double fx_, fy_, cx_, cy_, b_;
};

// prev_T_cur as (R, t); points map to the current camera as R^T (x - t).
struct Motion {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d ToCurrent(const Eigen::Vector3d& x) const {
    return r.transpose() * (x - t);
  }
};

struct Normal {
  Matrix6d h = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double cost = 0.0;  // sum of squared residuals, px^2
  int used = 0;       // points in front of the camera
};

Normal BuildNormal(const Projector& proj, const std::vector<Point>& pts,
                   const std::vector<int>& ids, const Motion& m) {
  Normal n;
  Eigen::Vector4d z;
  Eigen::Matrix<double, 4, 3> jp;
  Eigen::Matrix<double, 3, 6> dp;
  dp.rightCols<3>() = -Eigen::Matrix3d::Identity();
  for (int id : ids) {
    const Point& pt = pts[id];
    const Eigen::Vector3d p = m.ToCurrent(pt.x_prev);
    if (!proj.Project(p, &z, &jp)) continue;
    // d p / d xi for prev_T_cur * (Exp(dtheta), dt): [p]x and -I.
    dp.leftCols<3>() = Skew(p);
    const Eigen::Matrix<double, 4, 6> j = jp * dp;
    const Eigen::Vector4d r = pt.obs - z;
    n.h.noalias() += j.transpose() * j;
    n.g.noalias() += j.transpose() * r;
    n.cost += r.squaredNorm();
    ++n.used;
  }
  return n;
}

double Cost(const Projector& proj, const std::vector<Point>& pts,
            const std::vector<int>& ids, const Motion& m, int* used) {
  double cost = 0.0;
  *used = 0;
  Eigen::Vector4d z;
  for (int id : ids) {
    if (!proj.Project(m.ToCurrent(pts[id].x_prev), &z)) continue;
    cost += (pts[id].obs - z).squaredNorm();
    ++*used;
  }
  return cost;
}

Motion Apply(const Motion& m, const Vector6d& xi) {
  Motion out;
  out.t = m.t + m.r * xi.tail<3>();
  out.r = m.r * ExpSo3(xi.head<3>());
  return out;
}

struct SolveResult {
  bool ok = false;         // a usable solution (all points used, finite)
  bool converged = false;  // the step fell below the threshold
  int iterations = 0;
  Normal normal;  // at the solution
};

// Gauss-Newton with step halving when the cost goes up.
SolveResult Solve(const Projector& proj, const std::vector<Point>& pts,
                  const std::vector<int>& ids, int max_iterations,
                  double convergence_step, Motion* m) {
  SolveResult res;
  const int n = static_cast<int>(ids.size());
  Normal normal = BuildNormal(proj, pts, ids, *m);
  for (int it = 0; it < max_iterations; ++it) {
    res.iterations = it + 1;
    if (normal.used < n) return res;  // a point went behind the camera
    const Eigen::LDLT<Matrix6d> ldlt(normal.h);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return res;
    Vector6d step = ldlt.solve(normal.g);
    if (!step.allFinite()) return res;
    Motion next = Apply(*m, step);
    int used = 0;
    double cost = Cost(proj, pts, ids, next, &used);
    for (int k = 0; k < 8 && (used < n || cost > normal.cost); ++k) {
      step *= 0.5;
      next = Apply(*m, step);
      cost = Cost(proj, pts, ids, next, &used);
    }
    if (used < n) return res;
    *m = next;
    normal = BuildNormal(proj, pts, ids, *m);
    if (step.norm() < convergence_step || cost == 0.0) {
      res.converged = true;
      break;
    }
  }
  res.ok = normal.used == n && std::isfinite(normal.cost);
  res.normal = normal;
  return res;
}

// The points of `among` that reproject within the threshold in both images.
std::vector<int> Inliers(const Projector& proj, const std::vector<Point>& pts,
                         const std::vector<int>& among, const Motion& m,
                         double threshold_px) {
  std::vector<int> ids;
  const double t2 = threshold_px * threshold_px;
  Eigen::Vector4d z;
  for (int i : among) {
    if (!proj.Project(m.ToCurrent(pts[i].x_prev), &z)) continue;
    const Eigen::Vector4d r = pts[i].obs - z;
    if (r.head<2>().squaredNorm() < t2 && r.tail<2>().squaredNorm() < t2) {
      ids.push_back(i);
    }
  }
  return ids;
}

}  // namespace

bool MotionEstimatorOptions::IsValid(std::string* error) const {
  if (ransac_iterations < 1) {
    *error = "motion estimator: ransac_iterations must be >= 1";
    return false;
  }
  if (ransac_max_points != 0 && ransac_max_points < 3) {
    *error = "motion estimator: ransac_max_points must be 0 or >= 3";
    return false;
  }
  if (!(inlier_threshold_px > 0.0)) {
    *error = "motion estimator: inlier_threshold_px must be > 0";
    return false;
  }
  if (min_matches < 3 || min_inliers < 3) {
    *error = "motion estimator: min_matches and min_inliers must be >= 3";
    return false;
  }
  if (!(min_disparity_px > 0.0)) {
    *error = "motion estimator: min_disparity_px must be > 0";
    return false;
  }
  if (max_iterations < 1) {
    *error = "motion estimator: max_iterations must be >= 1";
    return false;
  }
  if (!(convergence_step > 0.0)) {
    *error = "motion estimator: convergence_step must be > 0";
    return false;
  }
  return true;
}

MotionEstimator::MotionEstimator(const StereoCalibration& calibration,
                                 const MotionEstimatorOptions& options)
    : calibration_(calibration), options_(options) {
  assert(calibration.fx_px > 0.0 && calibration.fy_px > 0.0 &&
         calibration.baseline_m > 0.0);
}

MotionEstimate MotionEstimator::Estimate(
    const std::vector<StereoMatch>& matches) const {
  MotionEstimate est;
  const Projector proj(calibration_);
  std::vector<Point> pts;
  std::vector<int> match_of_point;
  pts.reserve(matches.size());
  for (int i = 0; i < static_cast<int>(matches.size()); ++i) {
    const StereoMatch& m = matches[i];
    Point p;
    if (!proj.Triangulate(m, options_.min_disparity_px, &p.x_prev)) continue;
    p.obs << m.cur_left, m.cur_right;
    pts.push_back(p);
    match_of_point.push_back(i);
  }
  const int n = static_cast<int>(pts.size());
  est.matches = n;
  if (n < options_.min_matches) {
    est.failure = "too few matches: " + std::to_string(n) + " triangulated (" +
                  std::to_string(matches.size()) + " matched), need " +
                  std::to_string(options_.min_matches);
    return est;
  }

  // RANSAC runs on an evenly strided subset (matches come in image order,
  // so the subset stays spread over the image); the refinement uses all.
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  std::vector<int> subset;
  if (options_.ransac_max_points > 0 && n > options_.ransac_max_points) {
    subset.reserve(options_.ransac_max_points);
    for (int k = 0; k < options_.ransac_max_points; ++k) {
      subset.push_back(static_cast<int>(static_cast<int64_t>(k) * n /
                                        options_.ransac_max_points));
    }
  } else {
    subset = all;
  }
  const int ns = static_cast<int>(subset.size());

  // One generator per call so that each frame is reproducible on its own.
  std::mt19937 rng(options_.seed);
  Motion best;
  std::vector<int> best_inliers;
  std::vector<int> sample(3);
  for (int it = 0; it < options_.ransac_iterations; ++it) {
    sample[0] = static_cast<int>(rng() % ns);
    do {
      sample[1] = static_cast<int>(rng() % ns);
    } while (sample[1] == sample[0]);
    do {
      sample[2] = static_cast<int>(rng() % ns);
    } while (sample[2] == sample[0] || sample[2] == sample[1]);
    for (int& id : sample) id = subset[id];
    Motion m;  // libviso2 starts every hypothesis at zero motion
    const SolveResult s = Solve(proj, pts, sample, options_.max_iterations,
                                options_.convergence_step, &m);
    if (!s.ok) continue;
    std::vector<int> in =
        Inliers(proj, pts, subset, m, options_.inlier_threshold_px);
    if (in.size() > best_inliers.size()) {
      best_inliers = std::move(in);
      best = m;
    }
  }
  // The RANSAC winner's inliers among all points start the refinement.
  std::vector<int> inliers =
      best_inliers.empty()
          ? best_inliers
          : Inliers(proj, pts, all, best, options_.inlier_threshold_px);
  if (static_cast<int>(inliers.size()) < options_.min_inliers) {
    est.failure = "too few RANSAC inliers: " + std::to_string(inliers.size()) +
                  " of " + std::to_string(n) + ", need " +
                  std::to_string(options_.min_inliers);
    return est;
  }

  // Refine on all inliers; re-select the inliers with the refined motion
  // until the set settles (a few rounds at most).
  SolveResult s;
  Motion m = best;
  for (int round = 0; round < 4; ++round) {
    Motion refined = m;
    s = Solve(proj, pts, inliers, options_.max_iterations,
              options_.convergence_step, &refined);
    if (!s.ok) break;
    m = refined;
    std::vector<int> next =
        Inliers(proj, pts, all, m, options_.inlier_threshold_px);
    if (next == inliers) break;
    if (static_cast<int>(next.size()) < options_.min_inliers) break;
    inliers = std::move(next);
  }
  est.inliers = static_cast<int>(inliers.size());
  if (!s.ok) {
    est.failure =
        "refinement on the inliers failed (singular or a point "
        "behind the camera)";
    return est;
  }
  if (!s.converged) {
    est.failure = "refinement did not converge in " +
                  std::to_string(options_.max_iterations) + " iterations";
    return est;
  }
  if (est.inliers < options_.min_inliers) {
    est.failure =
        "too few inliers after refinement: " + std::to_string(est.inliers);
    return est;
  }
  const int residuals = 4 * est.inliers;
  const double sigma2 = s.normal.cost / std::max(residuals - 6, 1);
  const Eigen::LDLT<Matrix6d> ldlt(s.normal.h);
  est.covariance = sigma2 * ldlt.solve(Matrix6d::Identity());
  est.reprojection_rms_px = std::sqrt(s.normal.cost / (2.0 * est.inliers));
  est.iterations = s.iterations;
  est.camera_prev_T_cur.linear() = m.r;
  est.camera_prev_T_cur.translation() = m.t;
  est.inlier_ids.reserve(inliers.size());
  for (int id : inliers) est.inlier_ids.push_back(match_of_point[id]);
  est.valid = true;
  return est;
}

}  // namespace pgloc
