#include "vo/circle_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>
#include <utility>
#include <vector>

namespace pgloc {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kDisparity = 12;  // px, fronto-parallel plane
constexpr int kFlowU = 9;       // px, previous -> current left
constexpr int kFlowV = -5;

cv::Mat RandomTexture(int width, int height, unsigned seed) {
  cv::Mat coarse(height / 4 + 1, width / 4 + 1, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  return fine;
}

// The four images of a fronto-parallel textured plane: right(u, v) =
// left(u + disparity, v); current(u, v) = previous(u - flow_u, v - flow_v).
struct Quad {
  ImageFeatures prev_left, prev_right, cur_left, cur_right;
};

Quad MakeQuad(const FeatureOptions& options) {
  const cv::Mat texture = RandomTexture(kWidth + 100, kHeight + 100, 11);
  const int x0 = 40, y0 = 40;
  auto crop = [&](int x, int y) {
    return texture(cv::Rect(x, y, kWidth, kHeight)).clone();
  };
  Quad q;
  q.prev_left = *ExtractFeatures(crop(x0, y0), options);
  q.prev_right = *ExtractFeatures(crop(x0 + kDisparity, y0), options);
  q.cur_left = *ExtractFeatures(crop(x0 - kFlowU, y0 - kFlowV), options);
  q.cur_right =
      *ExtractFeatures(crop(x0 - kFlowU + kDisparity, y0 - kFlowV), options);
  return q;
}

TEST(CircleMatcher, MatchesShiftedStereoPairWithKnownDisparity) {
  const Quad q = MakeQuad(FeatureOptions());
  ASSERT_GT(q.cur_left.features.size(), 1000u);
  const CircleMatcher matcher{CircleMatcherOptions()};
  const std::vector<StereoMatch> m =
      matcher.Match(q.prev_left, q.prev_right, q.cur_left, q.cur_right);
  // Features near the borders lose their partner to the shifts.
  int interior = 0;
  for (const Feature& f : q.cur_left.features) {
    if (f.u_px > 40 && f.u_px < kWidth - 40 && f.v_px > 20 &&
        f.v_px < kHeight - 20) {
      ++interior;
    }
  }
  std::printf("cur-left features %zu (%d interior), matches %zu\n",
              q.cur_left.features.size(), interior, m.size());
  EXPECT_GT(m.size(), 0.8 * interior);
  for (const StereoMatch& s : m) {
    EXPECT_NEAR(s.prev_left.x() - s.prev_right.x(), kDisparity, 0.5);
    EXPECT_NEAR(s.cur_left.x() - s.cur_right.x(), kDisparity, 0.5);
    EXPECT_NEAR(s.prev_left.y(), s.prev_right.y(), 0.5);
    EXPECT_NEAR(s.cur_left.y(), s.cur_right.y(), 0.5);
    EXPECT_NEAR(s.cur_left.x() - s.prev_left.x(), kFlowU, 0.5);
    EXPECT_NEAR(s.cur_left.y() - s.prev_left.y(), kFlowV, 0.5);
    const Feature& f = q.cur_left.features[s.cur_left_index];
    EXPECT_EQ(s.cur_left.x(), f.u_px);
    EXPECT_EQ(s.cur_left.y(), f.v_px);
  }
  // Splitting the work gives the same matches in the same order.
  const FeatureIndex pl(q.prev_left, 32), pr(q.prev_right, 32);
  const FeatureIndex cl(q.cur_left, 32), cr(q.cur_right, 32);
  const int n = static_cast<int>(q.cur_left.features.size());
  std::vector<StereoMatch> a = matcher.MatchRange(pl, pr, cl, cr, 0, n / 3);
  const std::vector<StereoMatch> b =
      matcher.MatchRange(pl, pr, cl, cr, n / 3, n);
  a.insert(a.end(), b.begin(), b.end());
  a = matcher.PostProcess(std::move(a), kWidth, kHeight);
  ASSERT_EQ(a.size(), m.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].cur_left_index, m[i].cur_left_index);
    EXPECT_EQ(a[i].prev_right, m[i].prev_right);
  }
}

TEST(CircleMatcher, SubpixelDisparity) {
  // Right image shifted by 12.5 px (bilinear): sub-pixel refinement gets the
  // half pixel, integer matching cannot.
  const cv::Mat texture = RandomTexture(kWidth + 100, kHeight + 100, 5);
  const cv::Mat left = texture(cv::Rect(40, 40, kWidth, kHeight)).clone();
  cv::Mat right;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -52.5, 0, 1, -40);
  cv::warpAffine(texture, right, shift, cv::Size(kWidth, kHeight),
                 cv::INTER_LINEAR);
  const ImageFeatures fl = *ExtractFeatures(left, FeatureOptions());
  const ImageFeatures fr = *ExtractFeatures(right, FeatureOptions());
  // A static scene: previous pair = current pair.
  const std::vector<StereoMatch> m =
      CircleMatcher(CircleMatcherOptions()).Match(fl, fr, fl, fr);
  ASSERT_GT(m.size(), 500u);
  double sum = 0.0, sum2 = 0.0;
  for (const StereoMatch& s : m) {
    const double d = s.cur_left.x() - s.cur_right.x();
    sum += d;
    sum2 += (d - 12.5) * (d - 12.5);
  }
  const double mean = sum / m.size(), rms = std::sqrt(sum2 / m.size());
  std::printf("sub-pixel disparity: mean %.3f px, rms error %.3f px\n", mean,
              rms);
  EXPECT_NEAR(mean, 12.5, 0.1);
  EXPECT_LT(rms, 0.2);
}

TEST(CircleMatcher, InconsistentMatchesDoNotCloseTheCircle) {
  // Dense features (the decoys must be reachable through a dense field).
  FeatureOptions dense;
  dense.nms_n_px = 3;
  dense.response_threshold = 50;
  Quad q = MakeQuad(dense);
  const CircleMatcher matcher{CircleMatcherOptions()};
  const std::vector<StereoMatch> clean =
      matcher.Match(q.prev_left, q.prev_right, q.cur_left, q.cur_right);
  ASSERT_GT(clean.size(), 200u);
  // For some matched features A, plant in the current right image a decoy D
  // 4 px below A's true partner (off A's epipolar line) that the window
  // search prefers (exact descriptor, the true partner's is perturbed), and
  // in the current left image a partner E for D on D's row. The circle
  // A -> prev-left -> prev-right -> D -> E then ends at E, not A.
  std::set<int> planted;
  std::set<int> decoys_left;
  for (size_t k = 0; k < clean.size(); k += 10) {
    const StereoMatch& s = clean[k];
    int true_right = -1;
    for (size_t j = 0; j < q.cur_right.features.size(); ++j) {
      const Feature& f = q.cur_right.features[j];
      if (std::abs(f.u_px - s.cur_right.x()) < 0.5 &&
          std::abs(f.v_px - s.cur_right.y()) < 0.5 &&
          f.feature_class ==
              q.cur_left.features[s.cur_left_index].feature_class) {
        true_right = static_cast<int>(j);
      }
    }
    if (true_right < 0) continue;
    Feature d = q.cur_right.features[true_right];
    d.v_px += 4;
    if (d.v_px >= kHeight - 20) continue;
    Feature e = d;
    e.u_px += kDisparity;
    for (int b = 0; b < 6; ++b) {
      uint8_t& x = q.cur_right.features[true_right].descriptor[b];
      x = static_cast<uint8_t>(x < 128 ? x + 40 : x - 40);
    }
    q.cur_right.features.push_back(d);
    decoys_left.insert(static_cast<int>(q.cur_left.features.size()));
    q.cur_left.features.push_back(e);
    planted.insert(s.cur_left_index);
  }
  ASSERT_GT(planted.size(), 20u);
  const std::vector<StereoMatch> m =
      matcher.Match(q.prev_left, q.prev_right, q.cur_left, q.cur_right);
  int decoy_circles = 0;
  for (const StereoMatch& s : m) {
    EXPECT_EQ(planted.count(s.cur_left_index), 0u)
        << "planted feature " << s.cur_left_index << " closed its circle";
    if (decoys_left.count(s.cur_left_index)) {
      ++decoy_circles;  // E -> ... -> D -> E is a consistent circle
      continue;
    }
    EXPECT_NEAR(s.prev_left.x() - s.prev_right.x(), kDisparity, 0.5);
    EXPECT_NEAR(s.cur_left.x() - s.cur_right.x(), kDisparity, 0.5);
  }
  EXPECT_GT(decoy_circles, 0);  // the decoys were reachable
  // Everything else still matches.
  EXPECT_GT(m.size(), clean.size() - planted.size() - 10);
}

TEST(CircleMatcher, WindowLimitsTheTemporalSearch) {
  const Quad q = MakeQuad(FeatureOptions());
  CircleMatcherOptions options;
  options.window_px = 12;  // +-6 px: the true 9 px flow is outside
  const std::vector<StereoMatch> m = CircleMatcher(options).Match(
      q.prev_left, q.prev_right, q.cur_left, q.cur_right);
  // Whatever closes (look-alike features, consistent in both images since
  // the right image is an exact shift) stays inside the window.
  for (const StereoMatch& s : m) {
    // + 2 px: the sub-pixel refinement may move the match that far.
    EXPECT_LE(std::abs(s.cur_left.x() - s.prev_left.x()), 6.0 + 2.0);
    EXPECT_LE(std::abs(s.cur_left.y() - s.prev_left.y()), 6.0 + 2.0);
  }
  options.window_px = 24;
  EXPECT_GT(CircleMatcher(options)
                .Match(q.prev_left, q.prev_right, q.cur_left, q.cur_right)
                .size(),
            1000u);
}

TEST(CircleMatcher, BucketingKeepsAtMostNPerBucket) {
  const Quad q = MakeQuad(FeatureOptions());
  CircleMatcherOptions options;
  options.bucket_size_px = 50;
  options.max_matches_per_bucket = 3;
  const std::vector<StereoMatch> m = CircleMatcher(options).Match(
      q.prev_left, q.prev_right, q.cur_left, q.cur_right);
  std::vector<int> count(13 * 10, 0);
  for (const StereoMatch& s : m) {
    ++count[static_cast<int>(s.cur_left.y()) / 50 * 13 +
            static_cast<int>(s.cur_left.x()) / 50];
  }
  for (int c : count) EXPECT_LE(c, 3);
  EXPECT_GT(m.size(), 250u);
}

TEST(CircleMatcher, EmptyAndMismatchedInputs) {
  const CircleMatcher matcher{CircleMatcherOptions()};
  ImageFeatures empty;
  empty.width_px = kWidth;
  empty.height_px = kHeight;
  EXPECT_TRUE(matcher.Match(empty, empty, empty, empty).empty());
  const Quad q = MakeQuad(FeatureOptions());
  ImageFeatures other = q.cur_right;
  other.width_px = 320;
  EXPECT_TRUE(
      matcher.Match(q.prev_left, q.prev_right, q.cur_left, other).empty());
  CircleMatcherOptions bad;
  bad.max_disparity_px = 0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_TRUE(CircleMatcherOptions().IsValid(&error));
}

}  // namespace
}  // namespace pgloc
