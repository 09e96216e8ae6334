// Sparse image features for the stereo VO, after libviso2 (Geiger et al.,
// StereoScan 2011): 5x5 blob and corner filter responses, non-maximum
// suppression over n x n blocks, and a descriptor of Sobel responses sampled
// on a fixed sparse pattern around the feature (compared by the sum of
// absolute differences).
#ifndef PGLOC_VO_FEATURES_H_
#define PGLOC_VO_FEATURES_H_

#include <opencv2/core.hpp>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace pgloc {

// Which filter and which extremum found the feature. Only features of the
// same class are matched: a bright blob never matches a dark one.
enum class FeatureClass : uint8_t {
  kBlobMax = 0,
  kBlobMin = 1,
  kCornerMax = 2,
  kCornerMin = 3,
};
inline constexpr int kNumFeatureClasses = 4;

// 16 pattern pixels x (horizontal, vertical) Sobel, each as uint8
// (Sobel * sobel_scale + 128, saturated).
inline constexpr int kDescriptorBytes = 32;
using Descriptor = std::array<uint8_t, kDescriptorBytes>;

// Features lie at least this far from the image border, so that the
// descriptor pattern (radius 5), a +-2 px refinement search around it and the
// Sobel support stay inside the image.
inline constexpr int kFeatureMarginPx = 9;

struct Feature {
  int u_px = 0;  // column of the filter extremum, px
  int v_px = 0;  // row, px
  FeatureClass feature_class = FeatureClass::kBlobMax;
  int response = 0;  // |filter response| at the extremum, grey levels
  Descriptor descriptor{};
};

struct FeatureOptions {
  // n: an extremum must dominate its (2n+1) x (2n+1) neighbourhood, px.
  // Measured default 5 (libviso2: 3 on half-resolution images): on the
  // rendered urban drive (640 x 480, first 250 frames) n = 3 gives 1250
  // inliers at 82 ms/frame, n = 5 with threshold 100 gives 540 at 19-32 ms
  // with the same drift (0.15 %, 0.001 deg/m); EuRoC keeps ~1300 inliers.
  int nms_n_px = 5;
  // Minimum |response| of the 5x5 masks on 8-bit images, grey levels.
  int response_threshold = 100;
  // Sobel (3x3) to descriptor byte: value * sobel_scale + 128, unitless.
  double sobel_scale = 0.25;
  // Bucketing to spread features: keep at most max_features_per_bucket of
  // the strongest features in every bucket_size_px square; 0 = off. px.
  int bucket_size_px = 0;
  int max_features_per_bucket = 0;  // per bucket and class, count

  bool IsValid(std::string* error) const;
};

// The features of one image and the Sobel images their descriptors come
// from (kept so that matches can be refined at any pixel later).
struct ImageFeatures {
  int width_px = 0;
  int height_px = 0;
  cv::Mat sobel_u;  // CV_8UC1, horizontal Sobel * scale + 128
  cv::Mat sobel_v;  // CV_8UC1, vertical Sobel * scale + 128
  std::vector<Feature> features;
};

// Features of an 8-bit single-channel image. Errors: empty image, wrong
// type, image smaller than twice the margin, invalid options.
StatusOr<ImageFeatures> ExtractFeatures(const cv::Mat& image,
                                        const FeatureOptions& options);

// Descriptor at integer pixel (u, v) from the Sobel images; false when the
// pattern would leave the image.
bool ComputeDescriptor(const cv::Mat& sobel_u, const cv::Mat& sobel_v, int u,
                       int v, Descriptor* descriptor);

// Matching cost: sum of absolute differences of two descriptors.
inline int DescriptorSad(const Descriptor& a, const Descriptor& b) {
#ifdef __SSE2__
  // psadbw: 16 absolute differences summed per instruction, the hot loop of
  // the matcher.
  const __m128i a0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&a[0]));
  const __m128i a1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&a[16]));
  const __m128i b0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&b[0]));
  const __m128i b1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&b[16]));
  const __m128i s = _mm_add_epi64(_mm_sad_epu8(a0, b0), _mm_sad_epu8(a1, b1));
  return _mm_cvtsi128_si32(s) + _mm_cvtsi128_si32(_mm_srli_si128(s, 8));
#else
  int sum = 0;
  for (int i = 0; i < kDescriptorBytes; ++i) {
    const int d = static_cast<int>(a[i]) - static_cast<int>(b[i]);
    sum += d < 0 ? -d : d;
  }
  return sum;
#endif
}

}  // namespace pgloc

#endif  // PGLOC_VO_FEATURES_H_
