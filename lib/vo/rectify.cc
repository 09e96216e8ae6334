#include "vo/rectify.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "io/stereo/stereo_reader.h"
#include "io/text/format_util.h"

namespace pgloc {
namespace {

namespace fs = std::filesystem;

constexpr double kMinBaselineM = 1e-3;

std::string SizeText(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

cv::Mat ToCv(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.at<double>(i, j) = m(i, j);
  }
  return out;
}

Eigen::Matrix3d ToEigen3(const cv::Mat& m) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out(i, j) = m.at<double>(i, j);
  }
  return out;
}

// Why a raw camera cannot be rectified ("" if it can).
std::string RawCameraProblem(const RawCamera& cam) {
  if (cam.width_px <= 0 || cam.height_px <= 0) {
    return "image size " + SizeText(cam.width_px, cam.height_px) +
           " is not > 0";
  }
  if (!cam.K.allFinite() || !(cam.K(0, 0) > 0.0) || !(cam.K(1, 1) > 0.0)) {
    return "K must be finite with fx, fy > 0";
  }
  const size_t n = cam.distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    return "distortion must have 0, 4, 5, 8, 12 or 14 values, got " +
           std::to_string(n);
  }
  for (double d : cam.distortion) {
    if (!std::isfinite(d)) return "distortion is not finite";
  }
  return "";
}

cv::Mat Distortion(const RawCamera& cam) {
  if (cam.distortion.empty()) return cv::Mat::zeros(1, 4, CV_64F);
  cv::Mat d(1, static_cast<int>(cam.distortion.size()), CV_64F);
  for (size_t i = 0; i < cam.distortion.size(); ++i) {
    d.at<double>(0, static_cast<int>(i)) = cam.distortion[i];
  }
  return d;
}

// Reads an image as 8-bit grey; errors name the file.
StatusOr<cv::Mat> LoadGrey(const std::string& path, const char* which) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    return NotFoundError(path + ": " + which + " image not found");
  }
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return DataError(path + ": cannot decode " + which + " image: " + e.what());
  }
  if (image.empty()) {
    return DataError(path + ": cannot decode " + which +
                     " image (not an image file or unsupported format)");
  }
  if (image.depth() != CV_8U) {
    return DataError(path + ": " + which +
                     " image is not 8-bit (OpenCV depth " +
                     std::to_string(image.depth()) + ")");
  }
  if (image.channels() == 1) return image;
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    return DataError(path + ": " + which + " image has " +
                     std::to_string(image.channels()) +
                     " channels (expected 1, 3 or 4)");
  }
  return grey;
}

}  // namespace

bool StereoRectifierOptions::IsValid(std::string* error) const {
  if (!(alpha >= 0.0 && alpha <= 1.0)) {
    if (error != nullptr) {
      *error = "alpha must be in [0, 1], got " + FormatShortest(alpha);
    }
    return false;
  }
  return true;
}

StatusOr<StereoRectifier> StereoRectifier::Create(
    const StereoSequence& seq, const StereoRectifierOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgumentError(why);
  StereoRectifier r;
  if (seq.rectified) {
    r.calibration_ = seq.calibration;
    r.raw_width_px_ = seq.calibration.width_px;
    r.raw_height_px_ = seq.calibration.height_px;
    return r;
  }
  const std::string where = seq.source + ": cannot rectify: ";
  for (const auto& [name, cam] :
       {std::pair<const char*, const RawCamera*>{"left", &seq.left_raw},
        std::pair<const char*, const RawCamera*>{"right", &seq.right_raw}}) {
    const std::string problem = RawCameraProblem(*cam);
    if (!problem.empty()) {
      return DataError(where + name + " camera: " + problem);
    }
  }
  if (seq.left_raw.width_px != seq.right_raw.width_px ||
      seq.left_raw.height_px != seq.right_raw.height_px) {
    return DataError(
        where + "left and right image sizes differ (" +
        SizeText(seq.left_raw.width_px, seq.left_raw.height_px) + " vs " +
        SizeText(seq.right_raw.width_px, seq.right_raw.height_px) + ")");
  }
  const Eigen::Matrix4d rl = seq.right_T_left.matrix();
  if (!rl.allFinite()) return DataError(where + "right_T_left is not finite");
  if (seq.right_T_left.translation().norm() < kMinBaselineM) {
    return DataError(where + "baseline |right_T_left.t| = " +
                     FormatShortest(seq.right_T_left.translation().norm()) +
                     " m is under 1 mm");
  }

  const cv::Size size(seq.left_raw.width_px, seq.left_raw.height_px);
  const cv::Mat k1 = ToCv(seq.left_raw.K);
  const cv::Mat k2 = ToCv(seq.right_raw.K);
  const cv::Mat d1 = Distortion(seq.left_raw);
  const cv::Mat d2 = Distortion(seq.right_raw);
  const cv::Mat rot = ToCv(seq.right_T_left.linear());
  cv::Mat t(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    t.at<double>(i, 0) = seq.right_T_left.translation()(i);
  }
  cv::Mat r1, r2, p1, p2, q;
  try {
    cv::stereoRectify(k1, d1, k2, d2, size, rot, t, r1, r2, p1, p2, q,
                      cv::CALIB_ZERO_DISPARITY, options.alpha, size);
  } catch (const cv::Exception& e) {
    return DataError(where + "cv::stereoRectify failed: " + e.what());
  }
  const double fx = p1.at<double>(0, 0);
  const double tx = p2.at<double>(0, 3);
  const double ty = p2.at<double>(1, 3);
  if (!std::isfinite(fx) || !(fx > 0.0) || !std::isfinite(tx) ||
      !std::isfinite(ty)) {
    return DataError(where + "cv::stereoRectify gave an unusable projection");
  }
  if (std::fabs(ty) > std::fabs(tx)) {
    return DataError(where +
                     "the cameras are one above the other, not side by side "
                     "(vertical stereo is not supported)");
  }
  const double baseline = -tx / p2.at<double>(0, 0);
  if (!(baseline > 0.0)) {
    return DataError(where +
                     "the right camera is on the left camera's -x "
                     "(baseline " +
                     FormatShortest(baseline) + " m): cameras swapped?");
  }
  r.passthrough_ = false;
  r.raw_width_px_ = size.width;
  r.raw_height_px_ = size.height;
  r.left_rect_R_raw_ = ToEigen3(r1);
  r.right_rect_R_raw_ = ToEigen3(r2);
  StereoCalibration& c = r.calibration_;
  c.fx_px = fx;
  c.fy_px = p1.at<double>(1, 1);
  c.cx_px = p1.at<double>(0, 2);
  c.cy_px = p1.at<double>(1, 2);
  c.baseline_m = baseline;
  c.width_px = size.width;
  c.height_px = size.height;
  // vehicle_T_rect = vehicle_T_raw * raw_T_rect, raw_T_rect = [R1^T | 0].
  Eigen::Isometry3d raw_T_rect = Eigen::Isometry3d::Identity();
  raw_T_rect.linear() = r.left_rect_R_raw_.transpose();
  c.mount = MountFromVehicleTCamera(VehicleTCamera(seq.calibration.mount) *
                                    raw_T_rect);
  try {
    cv::initUndistortRectifyMap(k1, d1, r1, p1, size, CV_32FC1, r.left_map_x_,
                                r.left_map_y_);
    cv::initUndistortRectifyMap(k2, d2, r2, p2, size, CV_32FC1, r.right_map_x_,
                                r.right_map_y_);
  } catch (const cv::Exception& e) {
    return DataError(where + "cv::initUndistortRectifyMap failed: " + e.what());
  }
  return r;
}

Status StereoRectifier::Rectify(const cv::Mat& left_raw,
                                const cv::Mat& right_raw, cv::Mat* left,
                                cv::Mat* right) const {
  if (left_raw.type() != CV_8UC1 || right_raw.type() != CV_8UC1) {
    return InvalidArgumentError(
        "StereoRectifier::Rectify: images must be 8-bit single-channel");
  }
  if (left_raw.size() != right_raw.size()) {
    return InvalidArgumentError(
        "StereoRectifier::Rectify: left and right sizes differ (" +
        SizeText(left_raw.cols, left_raw.rows) + " vs " +
        SizeText(right_raw.cols, right_raw.rows) + ")");
  }
  if (passthrough_) {
    left_raw.copyTo(*left);
    right_raw.copyTo(*right);
    return Status::Ok();
  }
  if (left_raw.cols != raw_width_px_ || left_raw.rows != raw_height_px_) {
    return InvalidArgumentError("StereoRectifier::Rectify: images are " +
                                SizeText(left_raw.cols, left_raw.rows) +
                                ", the calibration is for " +
                                SizeText(raw_width_px_, raw_height_px_));
  }
  // remap writes into *left; never let it alias an input.
  cv::Mat l, r;
  try {
    cv::remap(left_raw, l, left_map_x_, left_map_y_, cv::INTER_LINEAR,
              cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::remap(right_raw, r, right_map_x_, right_map_y_, cv::INTER_LINEAR,
              cv::BORDER_CONSTANT, cv::Scalar(0));
  } catch (const cv::Exception& e) {
    return Status(StatusCode::kInternal,
                  std::string("cv::remap failed: ") + e.what());
  }
  *left = l;
  *right = r;
  return Status::Ok();
}

StatusOr<std::pair<cv::Mat, cv::Mat>> LoadStereoPair(
    const StereoSequence& seq, size_t index, const StereoRectifier* rectifier) {
  if (index >= seq.frames.size()) {
    return InvalidArgumentError(seq.source + ": frame index " +
                                std::to_string(index) + " out of range (" +
                                std::to_string(seq.frames.size()) + " frames)");
  }
  if (!seq.rectified && (rectifier == nullptr || rectifier->passthrough())) {
    return InvalidArgumentError(
        seq.source +
        ": raw (unrectified) sequence: LoadStereoPair needs the "
        "StereoRectifier created from it");
  }
  const StereoFrame& f = seq.frames[index];
  PGLOC_ASSIGN_OR_RETURN(cv::Mat left, LoadGrey(f.left_path, "left"));
  PGLOC_ASSIGN_OR_RETURN(cv::Mat right, LoadGrey(f.right_path, "right"));
  if (left.size() != right.size()) {
    return DataError(f.right_path + ": right image is " +
                     SizeText(right.cols, right.rows) + " but the left (" +
                     f.left_path + ") is " + SizeText(left.cols, left.rows));
  }
  int want_w = seq.calibration.width_px;
  int want_h = seq.calibration.height_px;
  if (!seq.rectified) {
    want_w = rectifier->raw_width_px();
    want_h = rectifier->raw_height_px();
  }
  if ((want_w > 0 && left.cols != want_w) ||
      (want_h > 0 && left.rows != want_h)) {
    return DataError(f.left_path + ": image is " +
                     SizeText(left.cols, left.rows) +
                     " but the calibration is for " + SizeText(want_w, want_h));
  }
  if (seq.rectified) return std::make_pair(left, right);
  std::pair<cv::Mat, cv::Mat> out;
  PGLOC_RETURN_IF_ERROR(
      rectifier->Rectify(left, right, &out.first, &out.second));
  return out;
}

}  // namespace pgloc
