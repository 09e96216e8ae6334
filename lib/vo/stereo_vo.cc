#include "vo/stereo_vo.h"

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "vo/vo_worker.h"

namespace pgloc {

bool StereoVoOptions::IsValid(std::string* error) const {
  if (!features.IsValid(error) || !matcher.IsValid(error) ||
      !motion.IsValid(error) || !filter.IsValid(error)) {
    return false;
  }
  if (num_threads != 1 && num_threads != 2) {
    *error = "stereo vo: num_threads must be 1 or 2";
    return false;
  }
  if (min_features < 0) {
    *error = "stereo vo: min_features must be >= 0";
    return false;
  }
  return true;
}

bool IsValidStereoCalibration(const StereoCalibration& c, std::string* error) {
  if (!(c.fx_px > 0.0) || !(c.fy_px > 0.0) || !std::isfinite(c.fx_px) ||
      !std::isfinite(c.fy_px)) {
    *error = "calibration: focal lengths must be finite and > 0";
    return false;
  }
  if (!std::isfinite(c.cx_px) || !std::isfinite(c.cy_px)) {
    *error = "calibration: principal point must be finite";
    return false;
  }
  if (!(c.baseline_m > 0.0) || !std::isfinite(c.baseline_m)) {
    *error = "calibration: baseline must be finite and > 0";
    return false;
  }
  if (c.width_px < 0 || c.height_px < 0) {
    *error = "calibration: image size must be >= 0";
    return false;
  }
  return true;
}

StereoVo::StereoVo(const StereoCalibration& calibration,
                   const StereoVoOptions& options)
    : calibration_(calibration), options_(options) {
  std::string error;
  if (!IsValidStereoCalibration(calibration, &error) ||
      !options.IsValid(&error)) {
    status_ = InvalidArgumentError(error);
    return;
  }
  matcher_ = std::make_unique<CircleMatcher>(options.matcher);
  estimator_ = std::make_unique<MotionEstimator>(calibration, options.motion);
  filter_ = std::make_unique<MotionFilter>(options.filter);
  if (options.num_threads == 2) worker_ = std::make_unique<VoWorker>();
}

StereoVo::~StereoVo() = default;
StereoVo::StereoVo(StereoVo&&) noexcept = default;
StereoVo& StereoVo::operator=(StereoVo&&) noexcept = default;

void StereoVo::Reset() {
  has_prev_ = false;
  prev_left_ = ImageFeatures();
  prev_right_ = ImageFeatures();
  if (filter_) filter_->Reset();
}

template <typename L, typename R>
void StereoVo::RunPair(L&& left, R&& right) {
  if (worker_) {
    worker_->Start(std::function<void()>(std::forward<R>(right)));
    left();
    worker_->Wait();
  } else {
    left();
    right();
  }
}

StereoVoResult StereoVo::Process(const cv::Mat& left, const cv::Mat& right,
                                 double t_s) {
  StereoVoResult result;
  result.t_cur_s = t_s;
  result.t_prev_s = has_prev_ ? t_prev_s_ : t_s;
  if (!status_.ok()) {
    result.failure = "invalid configuration: " + status_.message();
    return result;
  }
  if (!std::isfinite(t_s)) {
    result.failure = "time stamp is not finite";
    return result;
  }
  if (left.empty() || right.empty() || left.type() != CV_8UC1 ||
      right.type() != CV_8UC1 || left.size() != right.size()) {
    result.failure =
        "images must be non-empty, 8-bit single-channel and of equal size";
    return result;
  }
  if ((calibration_.width_px > 0 && left.cols != calibration_.width_px) ||
      (calibration_.height_px > 0 && left.rows != calibration_.height_px)) {
    result.failure = "image size differs from the calibration's";
    return result;
  }

  StatusOr<ImageFeatures> cur_left = Status();
  StatusOr<ImageFeatures> cur_right = Status();
  RunPair([&] { cur_left = ExtractFeatures(left, options_.features); },
          [&] { cur_right = ExtractFeatures(right, options_.features); });
  if (!cur_left.ok() || !cur_right.ok()) {
    result.failure = "feature extraction: " +
                     (cur_left.ok() ? cur_right : cur_left).status().message();
    Reset();  // the sequence is broken here
    return result;
  }
  result.features_left = static_cast<int>(cur_left->features.size());
  result.features_right = static_cast<int>(cur_right->features.size());

  std::string restart;
  if (!has_prev_) {
    restart = "first frame";
  } else if (!(t_s > t_prev_s_)) {
    restart = "time stamp not after the previous frame's";
  } else if (prev_left_.width_px != cur_left->width_px ||
             prev_left_.height_px != cur_left->height_px) {
    restart = "image size changed";
  }
  if (!restart.empty()) {
    // Start over from this frame.
    if (has_prev_) filter_->Reset();
    result.failure = restart;
    prev_left_ = std::move(*cur_left);
    prev_right_ = std::move(*cur_right);
    has_prev_ = true;
    t_prev_s_ = t_s;
    return result;
  }

  MotionEstimate estimate;
  if (result.features_left < options_.min_features ||
      result.features_right < options_.min_features) {
    estimate.failure =
        "too few features: " + std::to_string(result.features_left) +
        " left, " + std::to_string(result.features_right) + " right, need " +
        std::to_string(options_.min_features);
  } else {
    const int cell = options_.matcher.cell_size_px;
    const FeatureIndex pl(prev_left_, cell), pr(prev_right_, cell);
    const FeatureIndex cl(*cur_left, cell), cr(*cur_right, cell);
    const int n = result.features_left;
    const int w = cur_left->width_px, h = cur_left->height_px;
    // Split point for the two threads; the concatenation equals one pass,
    // whatever the split.
    const int half = worker_ ? n / 2 : n;
    std::vector<StereoMatch> all, second;
    RunPair([&] { all = matcher_->MatchRange(pl, pr, cl, cr, 0, half); },
            [&] { second = matcher_->MatchRange(pl, pr, cl, cr, half, n); });
    all.insert(all.end(), second.begin(), second.end());
    std::vector<StereoMatch> matches =
        matcher_->PostProcess(std::move(all), w, h);
    result.matches = static_cast<int>(matches.size());
    estimate = estimator_->Estimate(matches);
    result.inliers = estimate.inliers;
    result.reprojection_rms_px = estimate.reprojection_rms_px;
  }

  const FilteredMotion filtered =
      filter_->Update(estimate.valid, estimate.camera_prev_T_cur,
                      estimate.covariance, t_s - t_prev_s_);
  result.valid = filtered.valid;
  result.bridged = filtered.bridged;
  if (!estimate.valid) {
    result.failure = estimate.failure;
    if (!filtered.valid) result.failure += "; " + filtered.failure;
  } else if (!filtered.valid || filtered.bridged) {
    result.failure = filtered.failure;
  }
  if (filtered.valid) {
    result.camera_prev_T_cur = filtered.camera_prev_T_cur;
    result.covariance = filtered.covariance;
  }

  prev_left_ = std::move(*cur_left);
  prev_right_ = std::move(*cur_right);
  t_prev_s_ = t_s;
  return result;
}

}  // namespace pgloc
