#include "vo/motion_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace pgloc {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

constexpr double kDt = 0.1;  // s

// 10 m/s forward and 0.1 rad/s yaw: per frame 1 m and 0.01 rad.
Eigen::Isometry3d TrueMotion() {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() =
      Eigen::AngleAxisd(0.01, -Eigen::Vector3d::UnitY()).toRotationMatrix();
  m.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  return m;
}

Matrix6d MeasurementCovariance(double sigma_r, double sigma_t) {
  Matrix6d c = Matrix6d::Zero();
  c.diagonal() << sigma_r * sigma_r, sigma_r * sigma_r, sigma_r * sigma_r,
      sigma_t * sigma_t, sigma_t * sigma_t, sigma_t * sigma_t;
  return c;
}

Eigen::Isometry3d Noisy(const Eigen::Isometry3d& m, double sigma_r,
                        double sigma_t, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d w(sigma_r * n(*rng), sigma_r * n(*rng),
                          sigma_r * n(*rng));
  Eigen::Isometry3d out = m;
  out.linear() = m.linear() *
                 Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  out.translation() +=
      Eigen::Vector3d(sigma_t * n(*rng), sigma_t * n(*rng), sigma_t * n(*rng));
  return out;
}

double TranslationError(const Eigen::Isometry3d& a,
                        const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

TEST(MotionFilter, SmoothsConstantMotion) {
  MotionFilterOptions options;
  options.rotation_accel_std_radps2 = 0.01;
  options.translation_accel_std_mps2 = 0.05;
  MotionFilter filter(options);
  std::mt19937 rng(1);
  const double sr = 0.002, st = 0.03;
  double raw2 = 0.0, filtered2 = 0.0;
  int n = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Isometry3d z = Noisy(TrueMotion(), sr, st, &rng);
    const FilteredMotion f =
        filter.Update(true, z, MeasurementCovariance(sr, st), kDt);
    ASSERT_TRUE(f.valid) << f.failure;
    EXPECT_FALSE(f.bridged);
    if (k < 20) continue;  // settling
    raw2 += std::pow(TranslationError(z, TrueMotion()), 2);
    filtered2 +=
        std::pow(TranslationError(f.camera_prev_T_cur, TrueMotion()), 2);
    ++n;
  }
  const double raw = std::sqrt(raw2 / n), filtered = std::sqrt(filtered2 / n);
  std::printf("translation rms error: raw %.2f mm, filtered %.2f mm\n",
              1e3 * raw, 1e3 * filtered);
  EXPECT_LT(filtered, 0.5 * raw);
}

TEST(MotionFilter, BridgesInvalidFramesByPrediction) {
  MotionFilterOptions options;
  options.max_bridged_frames = 2;
  MotionFilter filter(options);
  const Matrix6d cov = MeasurementCovariance(1e-3, 1e-2);
  EXPECT_FALSE(filter.Update(false, Eigen::Isometry3d::Identity(), cov, kDt)
                   .valid);  // nothing to bridge with yet
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(filter.Update(true, TrueMotion(), cov, kDt).valid);
  }
  const FilteredMotion b1 =
      filter.Update(false, Eigen::Isometry3d::Identity(), cov, kDt);
  EXPECT_TRUE(b1.valid);
  EXPECT_TRUE(b1.bridged);
  EXPECT_FALSE(b1.failure.empty());
  EXPECT_LT(TranslationError(b1.camera_prev_T_cur, TrueMotion()), 1e-9);
  // The prediction over a longer gap scales with dt.
  const FilteredMotion b2 =
      filter.Update(false, Eigen::Isometry3d::Identity(), cov, 2 * kDt);
  EXPECT_TRUE(b2.valid && b2.bridged);
  EXPECT_NEAR(b2.camera_prev_T_cur.translation().z(), 2.0, 1e-9);
  // Uncertainty grows while bridging.
  EXPECT_GT(b2.covariance(5, 5), b1.covariance(5, 5));
  // Limit of 2 bridged frames reached.
  const FilteredMotion b3 =
      filter.Update(false, Eigen::Isometry3d::Identity(), cov, kDt);
  EXPECT_FALSE(b3.valid);
  EXPECT_NE(b3.failure.find("limit"), std::string::npos);
  EXPECT_FALSE(filter.initialized());
}

TEST(MotionFilter, DisabledPassesThrough) {
  MotionFilterOptions options;
  options.enabled = false;
  MotionFilter filter(options);
  std::mt19937 rng(2);
  const Matrix6d cov = MeasurementCovariance(1e-3, 1e-2);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Isometry3d z = Noisy(TrueMotion(), 1e-3, 1e-2, &rng);
    const FilteredMotion f = filter.Update(true, z, cov, kDt);
    EXPECT_TRUE(f.valid);
    EXPECT_TRUE(f.camera_prev_T_cur.matrix() == z.matrix());
    EXPECT_TRUE(f.covariance == cov);
  }
  EXPECT_FALSE(filter.Update(false, TrueMotion(), cov, kDt).valid);
}

TEST(MotionFilter, GateRejectsAJump) {
  MotionFilterOptions options;
  options.gate_chi2 = 30.0;
  MotionFilter filter(options);
  const Matrix6d cov = MeasurementCovariance(1e-3, 1e-2);
  for (int k = 0; k < 5; ++k) filter.Update(true, TrueMotion(), cov, kDt);
  Eigen::Isometry3d jump = TrueMotion();
  jump.translation().z() = 3.0;  // 2 m off, ~6 sigma of the process noise
  const FilteredMotion f = filter.Update(true, jump, cov, kDt);
  EXPECT_TRUE(f.valid);
  EXPECT_TRUE(f.bridged);
  EXPECT_NE(f.failure.find("gated"), std::string::npos);
  EXPECT_NEAR(f.camera_prev_T_cur.translation().z(), 1.0, 1e-6);
}

TEST(MotionFilter, BadTimeStepIsInvalid) {
  MotionFilter filter{MotionFilterOptions()};
  const Matrix6d cov = MeasurementCovariance(1e-3, 1e-2);
  EXPECT_FALSE(filter.Update(true, TrueMotion(), cov, 0.0).valid);
  EXPECT_FALSE(filter.Update(true, TrueMotion(), cov, -0.1).valid);
  std::string error;
  MotionFilterOptions bad;
  bad.translation_accel_std_mps2 = 0.0;
  EXPECT_FALSE(bad.IsValid(&error));
}

}  // namespace
}  // namespace pgloc
