#include "vo/features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <tuple>
#include <utility>
#include <vector>

namespace pgloc {
namespace {

struct Blob {
  double u_px;
  double v_px;
  double amplitude;  // grey levels, sign = bright / dark
};

// Flat grey image with isolated Gaussian blobs (sigma 1.5 px).
cv::Mat BlobImage(const std::vector<Blob>& blobs) {
  cv::Mat img(240, 320, CV_8UC1);
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      double value = 128.0;
      for (const Blob& b : blobs) {
        const double du = u - b.u_px, dv = v - b.v_px;
        value += b.amplitude * std::exp(-(du * du + dv * dv) / (2.0 * 2.25));
      }
      img.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(value);
    }
  }
  return img;
}

cv::Mat RandomTexture(int width, int height, unsigned seed) {
  cv::Mat coarse(height / 4 + 1, width / 4 + 1, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  return fine;
}

bool IsBlob(FeatureClass c) {
  return c == FeatureClass::kBlobMax || c == FeatureClass::kBlobMin;
}

TEST(ExtractFeatures, OneMaximumPerGaussianBlob) {
  std::vector<Blob> blobs;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 4; ++j) {
      // Fractional positions, 45 px apart; alternate bright and dark.
      blobs.push_back({30.0 + 45.0 * i + 0.3 * j, 40.0 + 50.0 * j + 0.4 * i,
                       ((i + j) % 2 == 0) ? 90.0 : -90.0});
    }
  }
  // The centre-surround mask also has weak opposite-sign extrema on the
  // blob's flanks (about 15 % of the peak response of ~780); the threshold
  // keeps only the centres.
  FeatureOptions options;
  options.response_threshold = 300;
  const StatusOr<ImageFeatures> f = ExtractFeatures(BlobImage(blobs), options);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->width_px, 320);
  EXPECT_EQ(f->height_px, 240);
  int blob_features = 0;
  std::vector<int> hits(blobs.size(), 0);
  for (const Feature& g : f->features) {
    if (!IsBlob(g.feature_class)) continue;
    ++blob_features;
    for (size_t b = 0; b < blobs.size(); ++b) {
      const double du = g.u_px - blobs[b].u_px, dv = g.v_px - blobs[b].v_px;
      if (std::abs(du) <= 1.0 && std::abs(dv) <= 1.0) {
        ++hits[b];
        const FeatureClass expected = blobs[b].amplitude > 0
                                          ? FeatureClass::kBlobMax
                                          : FeatureClass::kBlobMin;
        EXPECT_EQ(g.feature_class, expected) << "blob " << b;
      }
    }
  }
  // Exactly one blob feature per blob, each within 1 px, and no others.
  EXPECT_EQ(blob_features, static_cast<int>(blobs.size()));
  for (size_t b = 0; b < blobs.size(); ++b) {
    EXPECT_EQ(hits[b], 1) << "blob " << b << " at " << blobs[b].u_px << ", "
                          << blobs[b].v_px;
  }
}

TEST(ExtractFeatures, FlatImageHasNoFeatures) {
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(77));
  const StatusOr<ImageFeatures> f = ExtractFeatures(flat, FeatureOptions());
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->features.empty());
}

TEST(ExtractFeatures, ShiftedImageGivesShiftedFeaturesAndSameDescriptors) {
  const cv::Mat texture = RandomTexture(400, 300, 7);
  const int du = 7, dv = -4;
  // b(u, v) = a(u - du, v - dv): the same content moved by (du, dv).
  const cv::Mat a = texture(cv::Rect(20, 20, 320, 240)).clone();
  const cv::Mat b = texture(cv::Rect(20 - du, 20 - dv, 320, 240)).clone();
  const StatusOr<ImageFeatures> fa = ExtractFeatures(a, FeatureOptions());
  const StatusOr<ImageFeatures> fb = ExtractFeatures(b, FeatureOptions());
  ASSERT_TRUE(fa.ok() && fb.ok());
  ASSERT_GT(fa->features.size(), 200u);
  std::map<std::tuple<int, int, int>, const Feature*> in_b;
  for (const Feature& g : fb->features) {
    in_b[{g.u_px, g.v_px, static_cast<int>(g.feature_class)}] = &g;
  }
  int interior = 0, found = 0;
  for (const Feature& g : fa->features) {
    // Away from the borders, where the shift brings in new content.
    if (g.u_px < 30 || g.v_px < 30 || g.u_px > 290 || g.v_px > 210) continue;
    ++interior;
    const auto it = in_b.find(
        {g.u_px + du, g.v_px + dv, static_cast<int>(g.feature_class)});
    if (it == in_b.end()) continue;
    ++found;
    EXPECT_EQ(it->second->feature_class, g.feature_class);
    EXPECT_EQ(it->second->descriptor, g.descriptor);
    EXPECT_EQ(DescriptorSad(it->second->descriptor, g.descriptor), 0);
  }
  // Block NMS depends a little on the block grid, so not all 100 %.
  EXPECT_GT(found, 0.9 * interior);

  // ComputeDescriptor at any interior pixel is shift invariant too.
  for (int v = 20; v < 220; v += 13) {
    for (int u = 20; u < 300; u += 17) {
      Descriptor da, db;
      ASSERT_TRUE(ComputeDescriptor(fa->sobel_u, fa->sobel_v, u, v, &da));
      ASSERT_TRUE(
          ComputeDescriptor(fb->sobel_u, fb->sobel_v, u + du, v + dv, &db));
      EXPECT_EQ(da, db);
    }
  }
  Descriptor d;
  EXPECT_FALSE(ComputeDescriptor(fa->sobel_u, fa->sobel_v, 2, 50, &d));
  EXPECT_FALSE(ComputeDescriptor(fa->sobel_u, fa->sobel_v, 50, 237, &d));
}

TEST(DescriptorSad, SumsAbsoluteDifferences) {
  Descriptor a{}, b{};
  for (int i = 0; i < kDescriptorBytes; ++i) {
    a[i] = static_cast<uint8_t>(i * 7);
    b[i] = static_cast<uint8_t>(255 - i * 3);
  }
  int expected = 0;
  for (int i = 0; i < kDescriptorBytes; ++i) expected += std::abs(a[i] - b[i]);
  EXPECT_EQ(DescriptorSad(a, b), expected);
  EXPECT_EQ(DescriptorSad(b, a), expected);
  EXPECT_EQ(DescriptorSad(a, a), 0);
}

TEST(ExtractFeatures, BucketingCapsFeaturesPerBucket) {
  const cv::Mat img = RandomTexture(320, 240, 3);
  FeatureOptions options;
  options.bucket_size_px = 40;
  options.max_features_per_bucket = 2;
  const StatusOr<ImageFeatures> all = ExtractFeatures(img, FeatureOptions());
  const StatusOr<ImageFeatures> f = ExtractFeatures(img, options);
  ASSERT_TRUE(all.ok() && f.ok());
  EXPECT_LT(f->features.size(), all->features.size());
  std::map<std::pair<int, int>, int> count;  // (bucket, class)
  for (const Feature& g : f->features) {
    const int bucket = (g.v_px / 40) * 8 + g.u_px / 40;
    ++count[{bucket, static_cast<int>(g.feature_class)}];
  }
  for (const auto& [key, n] : count) EXPECT_LE(n, 2);
  EXPECT_GT(f->features.size(), 100u);  // 48 buckets x 4 classes x 2 at most
}

TEST(ExtractFeatures, RejectsBadInput) {
  EXPECT_FALSE(ExtractFeatures(cv::Mat(), FeatureOptions()).ok());
  EXPECT_FALSE(ExtractFeatures(cv::Mat(50, 50, CV_8UC3, cv::Scalar(0, 0, 0)),
                               FeatureOptions())
                   .ok());
  EXPECT_FALSE(
      ExtractFeatures(cv::Mat(10, 50, CV_8UC1, cv::Scalar(0)), FeatureOptions())
          .ok());
  FeatureOptions bad;
  bad.nms_n_px = 0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(
      ExtractFeatures(cv::Mat(50, 50, CV_8UC1, cv::Scalar(0)), bad).ok());
  FeatureOptions half;
  half.bucket_size_px = 10;
  EXPECT_FALSE(half.IsValid(&error));
}

}  // namespace
}  // namespace pgloc
