#include "vo/motion_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

namespace pgloc {
namespace {

constexpr double kPi = 3.14159265358979323846;

StereoCalibration TestCalibration() {
  StereoCalibration c;
  c.fx_px = 520.0;
  c.fy_px = 520.0;
  c.cx_px = 320.0;
  c.cy_px = 240.0;
  c.baseline_m = 0.54;
  return c;
}

Eigen::Isometry3d TestMotion() {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() =
      (Eigen::AngleAxisd(2.0 * kPi / 180.0, -Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.5 * kPi / 180.0, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  m.translation() = Eigen::Vector3d(0.1, -0.05, 1.0);
  return m;
}

Eigen::Vector2d Project(const StereoCalibration& c, const Eigen::Vector3d& p,
                        double x_offset_m) {
  return Eigen::Vector2d(c.fx_px * (p.x() - x_offset_m) / p.z() + c.cx_px,
                         c.fy_px * p.y() / p.z() + c.cy_px);
}

bool InImage(const Eigen::Vector2d& z) {
  return z.x() >= 0 && z.x() < 640 && z.y() >= 0 && z.y() < 480;
}

struct Scenario {
  std::vector<StereoMatch> matches;
  std::set<int> outliers;
};

// Points in front of the previous camera, observed in all four images, with
// Gaussian pixel noise; a fraction of the matches get a wrong current
// observation (moving 5-40 px, epipolar-consistent like a moving object).
Scenario MakeScenario(int n, double noise_px, double outlier_fraction,
                      unsigned seed) {
  const StereoCalibration c = TestCalibration();
  const Eigen::Isometry3d cur_T_prev = TestMotion().inverse();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-12.0, 12.0), uy(-3.0, 2.0),
      uz(4.0, 35.0), uo(5.0, 40.0), sign(-1.0, 1.0), unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  Scenario s;
  while (static_cast<int>(s.matches.size()) < n) {
    const Eigen::Vector3d x(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3d y = cur_T_prev * x;
    if (y.z() < 1.0) continue;
    StereoMatch m;
    m.prev_left = Project(c, x, 0.0);
    m.prev_right = Project(c, x, c.baseline_m);
    m.cur_left = Project(c, y, 0.0);
    m.cur_right = Project(c, y, c.baseline_m);
    if (!InImage(m.prev_left) || !InImage(m.prev_right) ||
        !InImage(m.cur_left) || !InImage(m.cur_right)) {
      continue;
    }
    for (Eigen::Vector2d* z :
         {&m.prev_left, &m.prev_right, &m.cur_left, &m.cur_right}) {
      *z += Eigen::Vector2d(noise(rng), noise(rng));
    }
    if (unit(rng) < outlier_fraction) {
      const Eigen::Vector2d off(uo(rng) * (sign(rng) < 0 ? -1 : 1),
                                uo(rng) * (sign(rng) < 0 ? -1 : 1));
      m.cur_left += off;
      m.cur_right += off;
      s.outliers.insert(static_cast<int>(s.matches.size()));
    }
    s.matches.push_back(m);
  }
  return s;
}

double RotationErrorDeg(const Eigen::Isometry3d& a,
                        const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() *
         180.0 / kPi;
}

TEST(MotionEstimator, NoiseFreeRecoversMotionExactly) {
  const Scenario s = MakeScenario(300, 0.0, 0.0, 1);
  const MotionEstimator est(TestCalibration(), MotionEstimatorOptions());
  const MotionEstimate e = est.Estimate(s.matches);
  ASSERT_TRUE(e.valid) << e.failure;
  EXPECT_EQ(e.inliers, 300);
  EXPECT_LT(
      (e.camera_prev_T_cur.translation() - TestMotion().translation()).norm(),
      1e-6);
  EXPECT_LT(RotationErrorDeg(e.camera_prev_T_cur, TestMotion()) * kPi / 180.0,
            1e-6);
  EXPECT_LT(e.reprojection_rms_px, 1e-6);
}

TEST(MotionEstimator, RejectsOutliersAndRecoversMotionUnderNoise) {
  const Scenario s = MakeScenario(1500, 0.3, 0.3, 2);
  ASSERT_GT(s.outliers.size(), 350u);
  const MotionEstimator est(TestCalibration(), MotionEstimatorOptions());
  const MotionEstimate e = est.Estimate(s.matches);
  ASSERT_TRUE(e.valid) << e.failure;
  int outliers_kept = 0;
  for (int id : e.inlier_ids) outliers_kept += s.outliers.count(id);
  const double rejected =
      1.0 - static_cast<double>(outliers_kept) / s.outliers.size();
  const double t_err =
      (e.camera_prev_T_cur.translation() - TestMotion().translation()).norm();
  const double r_err = RotationErrorDeg(e.camera_prev_T_cur, TestMotion());
  std::printf(
      "matches %zu, outliers %zu, rejected %.1f %%, inliers %d, rms %.3f px, "
      "translation error %.2f mm, rotation error %.4f deg, sigma_t %.2f mm\n",
      s.matches.size(), s.outliers.size(), 100.0 * rejected, e.inliers,
      e.reprojection_rms_px, 1e3 * t_err, r_err,
      1e3 * std::sqrt(e.covariance.bottomRightCorner<3, 3>().trace()));
  EXPECT_GE(rejected, 0.95);
  // Nearly all true matches are kept.
  EXPECT_GT(e.inliers, 0.95 * (s.matches.size() - s.outliers.size()));
  EXPECT_LT(t_err, 0.005);
  EXPECT_LT(r_err, 0.01);
  // Per observation 0.3 sqrt(2) px from the current image, about as much
  // again from the triangulation in the noisy previous pair.
  EXPECT_GT(e.reprojection_rms_px, 0.3 * std::sqrt(2.0));
  EXPECT_LT(e.reprojection_rms_px, 0.6 * std::sqrt(2.0));
  // The covariance is a plausible size: error within a few sigma.
  const double sigma_t =
      std::sqrt(e.covariance.bottomRightCorner<3, 3>().trace());
  EXPECT_GT(sigma_t, 1e-5);
  EXPECT_LT(t_err, 6.0 * sigma_t);
  EXPECT_TRUE(e.covariance.isApprox(e.covariance.transpose()));
}

TEST(MotionEstimator, DeterministicForASeed) {
  const Scenario s = MakeScenario(400, 0.3, 0.3, 3);
  MotionEstimatorOptions options;
  options.seed = 17;
  const MotionEstimator est(TestCalibration(), options);
  const MotionEstimate a = est.Estimate(s.matches);
  const MotionEstimate b = est.Estimate(s.matches);
  ASSERT_TRUE(a.valid && b.valid);
  EXPECT_TRUE(a.camera_prev_T_cur.matrix() == b.camera_prev_T_cur.matrix());
  EXPECT_EQ(a.inlier_ids, b.inlier_ids);
}

TEST(MotionEstimator, TooFewMatchesOrInliersIsInvalidWithReason) {
  const MotionEstimator est(TestCalibration(), MotionEstimatorOptions());
  const MotionEstimate none = est.Estimate({});
  EXPECT_FALSE(none.valid);
  EXPECT_NE(none.failure.find("too few matches"), std::string::npos);

  Scenario s = MakeScenario(5, 0.0, 0.0, 4);
  EXPECT_FALSE(est.Estimate(s.matches).valid);

  // Pure garbage: independent random observations.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 640.0), v(0.0, 480.0),
      d(1.0, 60.0);
  std::vector<StereoMatch> garbage(200);
  for (StereoMatch& m : garbage) {
    m.prev_left = Eigen::Vector2d(u(rng), v(rng));
    m.prev_right = m.prev_left - Eigen::Vector2d(d(rng), 0.0);
    m.cur_left = Eigen::Vector2d(u(rng), v(rng));
    m.cur_right = m.cur_left - Eigen::Vector2d(d(rng), 0.0);
  }
  MotionEstimatorOptions strict;
  strict.min_inliers = 30;
  const MotionEstimate g =
      MotionEstimator(TestCalibration(), strict).Estimate(garbage);
  EXPECT_FALSE(g.valid);
  EXPECT_NE(g.failure.find("inliers"), std::string::npos) << g.failure;

  // Negative disparities cannot be triangulated.
  s = MakeScenario(50, 0.0, 0.0, 6);
  for (StereoMatch& m : s.matches) std::swap(m.prev_left, m.prev_right);
  const MotionEstimate neg = est.Estimate(s.matches);
  EXPECT_FALSE(neg.valid);
  EXPECT_EQ(neg.matches, 0);
}

TEST(MotionEstimatorOptions, Validation) {
  std::string error;
  EXPECT_TRUE(MotionEstimatorOptions().IsValid(&error));
  MotionEstimatorOptions o;
  o.inlier_threshold_px = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  o = MotionEstimatorOptions();
  o.min_inliers = 2;
  EXPECT_FALSE(o.IsValid(&error));
  o = MotionEstimatorOptions();
  o.ransac_max_points = 2;
  EXPECT_FALSE(o.IsValid(&error));
}

}  // namespace
}  // namespace pgloc
