#include "vo/features.h"

#include <algorithm>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <utility>

namespace pgloc {
namespace {

// Sparse descriptor pattern (du, dv), radius 5: an inner 3x3 ring at
// distance 2 and an outer ring at distance 4-5. Both Sobel images are
// sampled at the same 16 offsets.
constexpr int kPatternSize = 16;
constexpr int kPattern[kPatternSize][2] = {
    {-2, -2}, {0, -2}, {2, -2}, {-2, 0}, {2, 0}, {-2, 2}, {0, 2}, {2, 2},
    {-4, -4}, {0, -5}, {4, -4}, {-5, 0}, {5, 0}, {-4, 4}, {0, 5}, {4, 4}};
constexpr int kPatternRadiusPx = 5;

// Zero-sum 5x5 masks: a centre-surround blob mask and a checkerboard corner
// mask (the shapes libviso2 uses).
cv::Mat BlobKernel() {
  cv::Mat k(5, 5, CV_32F, cv::Scalar(-1.0f));
  for (int r = 1; r <= 3; ++r) {
    for (int c = 1; c <= 3; ++c) k.at<float>(r, c) = 1.0f;
  }
  k.at<float>(2, 2) = 8.0f;
  return k;
}

cv::Mat CornerKernel() {
  cv::Mat k(5, 5, CV_32F, cv::Scalar(0.0f));
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) {
      if (r == 2 || c == 2) continue;
      const bool top = r < 2, left = c < 2;
      k.at<float>(r, c) = (top == left) ? -1.0f : 1.0f;
    }
  }
  return k;
}

// Non-maximum suppression after Neubeck and Van Gool (block algorithm, as in
// libviso2): the extremum of each (n+1)^2 block is kept when no pixel of its
// (2n+1)^2 neighbourhood beats it. Ties go to the first pixel in raster order
// so that a plateau gives one feature.
void SuppressNonMaxima(const cv::Mat& response, int n, int threshold,
                       FeatureClass max_class, FeatureClass min_class,
                       std::vector<Feature>* out) {
  const int w = response.cols, h = response.rows;
  const int lo = kFeatureMarginPx;
  const int hi_u = w - kFeatureMarginPx;  // exclusive
  const int hi_v = h - kFeatureMarginPx;
  auto at = [&response](int v, int u) {
    return static_cast<int>(response.ptr<int16_t>(v)[u]);
  };
  for (int bv = lo; bv < hi_v; bv += n + 1) {
    for (int bu = lo; bu < hi_u; bu += n + 1) {
      int max_u = bu, max_v = bv, min_u = bu, min_v = bv;
      int max_val = at(bv, bu), min_val = max_val;
      const int ev = std::min(bv + n + 1, hi_v),
                eu = std::min(bu + n + 1, hi_u);
      for (int v = bv; v < ev; ++v) {
        const int16_t* row = response.ptr<int16_t>(v);
        for (int u = bu; u < eu; ++u) {
          const int val = row[u];
          if (val > max_val) {
            max_val = val;
            max_u = u;
            max_v = v;
          }
          if (val < min_val) {
            min_val = val;
            min_u = u;
            min_v = v;
          }
        }
      }
      // sign = +1 tests a maximum, -1 a minimum (on the negated response).
      auto dominates = [&](int cu, int cv, int val, int sign) {
        const int v0 = std::max(cv - n, lo), v1 = std::min(cv + n, hi_v - 1);
        const int u0 = std::max(cu - n, lo), u1 = std::min(cu + n, hi_u - 1);
        for (int v = v0; v <= v1; ++v) {
          const int16_t* row = response.ptr<int16_t>(v);
          for (int u = u0; u <= u1; ++u) {
            const int other = sign * row[u];
            if (other > val) return false;
            if (other == val && (v < cv || (v == cv && u < cu))) return false;
          }
        }
        return true;
      };
      if (max_val >= threshold && dominates(max_u, max_v, max_val, 1)) {
        Feature f;
        f.u_px = max_u;
        f.v_px = max_v;
        f.feature_class = max_class;
        f.response = max_val;
        out->push_back(f);
      }
      if (-min_val >= threshold && dominates(min_u, min_v, -min_val, -1)) {
        Feature f;
        f.u_px = min_u;
        f.v_px = min_v;
        f.feature_class = min_class;
        f.response = -min_val;
        out->push_back(f);
      }
    }
  }
}

// Keeps the strongest features per bucket and class; order of the survivors
// is the input order, so the result stays deterministic.
void Bucket(int bucket_px, int max_per_bucket, int width, int height,
            std::vector<Feature>* features) {
  const int nu = (width + bucket_px - 1) / bucket_px;
  const int nv = (height + bucket_px - 1) / bucket_px;
  std::vector<std::vector<int>> buckets(static_cast<size_t>(nu) * nv *
                                        kNumFeatureClasses);
  for (int i = 0; i < static_cast<int>(features->size()); ++i) {
    const Feature& f = (*features)[i];
    const size_t b =
        (static_cast<size_t>(f.v_px / bucket_px) * nu + f.u_px / bucket_px) *
            kNumFeatureClasses +
        static_cast<size_t>(f.feature_class);
    buckets[b].push_back(i);
  }
  std::vector<char> keep(features->size(), 0);
  for (std::vector<int>& b : buckets) {
    std::stable_sort(b.begin(), b.end(), [features](int x, int y) {
      return (*features)[x].response > (*features)[y].response;
    });
    for (int k = 0; k < std::min<int>(max_per_bucket, b.size()); ++k) {
      keep[b[k]] = 1;
    }
  }
  std::vector<Feature> kept;
  kept.reserve(features->size());
  for (size_t i = 0; i < features->size(); ++i) {
    if (keep[i]) kept.push_back((*features)[i]);
  }
  *features = std::move(kept);
}

}  // namespace

bool FeatureOptions::IsValid(std::string* error) const {
  if (nms_n_px < 1 || nms_n_px > 20) {
    *error = "features: nms_n_px must be in [1, 20]";
    return false;
  }
  if (response_threshold < 1) {
    *error = "features: response_threshold must be >= 1";
    return false;
  }
  if (!(sobel_scale > 0.0 && sobel_scale <= 4.0)) {
    *error = "features: sobel_scale must be in (0, 4]";
    return false;
  }
  if (bucket_size_px < 0 || max_features_per_bucket < 0) {
    *error =
        "features: bucket_size_px and max_features_per_bucket must be >= 0";
    return false;
  }
  if ((bucket_size_px > 0) != (max_features_per_bucket > 0)) {
    *error =
        "features: set both bucket_size_px and max_features_per_bucket, or "
        "neither";
    return false;
  }
  return true;
}

bool ComputeDescriptor(const cv::Mat& sobel_u, const cv::Mat& sobel_v, int u,
                       int v, Descriptor* descriptor) {
  if (u < kPatternRadiusPx || v < kPatternRadiusPx ||
      u >= sobel_u.cols - kPatternRadiusPx ||
      v >= sobel_u.rows - kPatternRadiusPx) {
    return false;
  }
  for (int i = 0; i < kPatternSize; ++i) {
    const int pu = u + kPattern[i][0], pv = v + kPattern[i][1];
    (*descriptor)[i] = sobel_u.ptr<uint8_t>(pv)[pu];
    (*descriptor)[i + kPatternSize] = sobel_v.ptr<uint8_t>(pv)[pu];
  }
  return true;
}

StatusOr<ImageFeatures> ExtractFeatures(const cv::Mat& image,
                                        const FeatureOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return InvalidArgumentError(error);
  if (image.empty()) return DataError("features: empty image");
  if (image.type() != CV_8UC1) {
    return DataError("features: image must be 8-bit single-channel");
  }
  if (image.cols <= 2 * kFeatureMarginPx ||
      image.rows <= 2 * kFeatureMarginPx) {
    return DataError("features: image smaller than " +
                     std::to_string(2 * kFeatureMarginPx + 1) + " px");
  }
  ImageFeatures out;
  out.width_px = image.cols;
  out.height_px = image.rows;
  cv::Sobel(image, out.sobel_u, CV_8U, 1, 0, 3, options.sobel_scale, 128.0,
            cv::BORDER_REPLICATE);
  cv::Sobel(image, out.sobel_v, CV_8U, 0, 1, 3, options.sobel_scale, 128.0,
            cv::BORDER_REPLICATE);

  // |responses| of the 5x5 masks are below 16 * 255, so int16 holds them.
  static_assert(16 * 255 < 32767, "int16 filter response");
  cv::Mat blob, corner;
  cv::filter2D(image, blob, CV_16S, BlobKernel(), cv::Point(-1, -1), 0.0,
               cv::BORDER_REPLICATE);
  cv::filter2D(image, corner, CV_16S, CornerKernel(), cv::Point(-1, -1), 0.0,
               cv::BORDER_REPLICATE);
  out.features.reserve(4096);
  SuppressNonMaxima(blob, options.nms_n_px, options.response_threshold,
                    FeatureClass::kBlobMax, FeatureClass::kBlobMin,
                    &out.features);
  SuppressNonMaxima(corner, options.nms_n_px, options.response_threshold,
                    FeatureClass::kCornerMax, FeatureClass::kCornerMin,
                    &out.features);
  if (options.bucket_size_px > 0) {
    Bucket(options.bucket_size_px, options.max_features_per_bucket, image.cols,
           image.rows, &out.features);
  }
  for (Feature& f : out.features) {
    // Always inside: the margin exceeds the pattern radius.
    ComputeDescriptor(out.sobel_u, out.sobel_v, f.u_px, f.v_px, &f.descriptor);
  }
  return out;
}

}  // namespace pgloc
