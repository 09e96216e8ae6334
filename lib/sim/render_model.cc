#include "sim/render_model.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <utility>

namespace pgloc {
namespace {

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Homography (h33 = 1) through four correspondences src -> dst, with Hartley
// normalisation for conditioning. False if the points are degenerate.
bool HomographyFrom4(const std::array<Eigen::Vector2d, 4>& src,
                     const std::array<Eigen::Vector2d, 4>& dst,
                     Eigen::Matrix3d* h) {
  auto normaliser = [](const std::array<Eigen::Vector2d, 4>& p) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& q : p) mean += q;
    mean /= 4.0;
    double spread = 0.0;
    for (const auto& q : p) spread += (q - mean).norm();
    spread /= 4.0;
    const double s = spread > 0.0 ? std::sqrt(2.0) / spread : 1.0;
    Eigen::Matrix3d t;
    t << s, 0.0, -s * mean.x(), 0.0, s, -s * mean.y(), 0.0, 0.0, 1.0;
    return t;
  };
  const Eigen::Matrix3d ts = normaliser(src), td = normaliser(dst);
  Eigen::Matrix<double, 8, 8> a;
  Eigen::Matrix<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d s = ts * src[i].homogeneous();
    const Eigen::Vector3d d = td * dst[i].homogeneous();
    const double x = s.x(), y = s.y(), u = d.x(), v = d.y();
    a.row(2 * i) << x, y, 1.0, 0.0, 0.0, 0.0, -x * u, -y * u;
    a.row(2 * i + 1) << 0.0, 0.0, 0.0, x, y, 1.0, -x * v, -y * v;
    b(2 * i) = u;
    b(2 * i + 1) = v;
  }
  Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(a);
  if (lu.rank() < 8) return false;
  const Eigen::Matrix<double, 8, 1> x = lu.solve(b);
  Eigen::Matrix3d hn;
  hn << x(0), x(1), x(2), x(3), x(4), x(5), x(6), x(7), 1.0;
  *h = td.inverse() * hn * ts;
  if (!h->allFinite() || std::abs(h->determinant()) < 1e-300) return false;
  return true;
}

// True if the 2D polygon p[0..3] is strictly convex (either orientation).
bool IsConvex(const std::array<Eigen::Vector2d, 4>& p, double eps) {
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e0 = p[(i + 1) % 4] - p[i];
    const Eigen::Vector2d e1 = p[(i + 2) % 4] - p[(i + 1) % 4];
    const double c = e0.x() * e1.y() - e0.y() * e1.x();
    if (std::abs(c) <= eps) return false;
    const int s = c > 0.0 ? 1 : -1;
    if (sign == 0) sign = s;
    if (s != sign) return false;
  }
  return true;
}

}  // namespace

StatusOr<int> RenderModel::AddTexture(const cv::Mat& grey) {
  if (grey.empty() || grey.type() != CV_8UC1) {
    return InvalidArgumentError("render texture must be a non-empty CV_8UC1");
  }
  Texture t;
  t.levels.push_back(grey);
  while (static_cast<int>(t.levels.size()) < kMaxLevels &&
         std::min(t.levels.back().cols, t.levels.back().rows) >= 16) {
    cv::Mat next;
    cv::pyrDown(t.levels.back(), next);
    t.levels.push_back(next);
  }
  textures_.push_back(std::move(t));
  return static_cast<int>(textures_.size()) - 1;
}

Status RenderModel::AddQuad(const TexturedQuad& quad) {
  if (quad.texture < 0 || quad.texture >= static_cast<int>(textures_.size())) {
    return InvalidArgumentError("render quad: unknown texture " +
                                std::to_string(quad.texture));
  }
  for (int i = 0; i < 4; ++i) {
    if (!AllFinite(quad.corners_m[i]) || !quad.texture_px[i].allFinite()) {
      return InvalidArgumentError("render quad: non-finite corner");
    }
  }
  const auto& c = quad.corners_m;
  // Newell's normal, robust for any planar polygon.
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) n += c[i].cross(c[(i + 1) % 4]);
  double size = 0.0;
  for (int i = 0; i < 4; ++i) size = std::max(size, (c[i] - c[0]).norm());
  if (!(size > 1e-6) || !(n.norm() > 1e-9 * size * size)) {
    return InvalidArgumentError("render quad: degenerate corners");
  }
  n.normalize();
  const Eigen::Vector3d centroid = (c[0] + c[1] + c[2] + c[3]) / 4.0;
  for (int i = 0; i < 4; ++i) {
    if (std::abs(n.dot(c[i] - centroid)) > 1e-6 * size + 1e-9) {
      return InvalidArgumentError("render quad: corners are not coplanar");
    }
  }
  Quad q;
  q.source = quad;
  q.origin = c[0];
  q.normal = n;
  q.e1 = (c[1] - c[0]).normalized();
  q.e2 = n.cross(q.e1);
  std::array<Eigen::Vector2d, 4> plane, tex;
  for (int i = 0; i < 4; ++i) {
    plane[i] =
        Eigen::Vector2d(q.e1.dot(c[i] - q.origin), q.e2.dot(c[i] - q.origin));
    tex[i] = quad.texture_px[i] - Eigen::Vector2d(0.5, 0.5);
  }
  if (!IsConvex(plane, 1e-9 * size * size)) {
    return InvalidArgumentError("render quad: corners are not convex");
  }
  double tex_size = 0.0;
  for (int i = 0; i < 4; ++i) {
    tex_size = std::max(tex_size, (tex[i] - tex[0]).norm());
  }
  if (!IsConvex(tex, 1e-9 * tex_size * tex_size)) {
    return InvalidArgumentError(
        "render quad: texture corners are degenerate or not convex");
  }
  if (!HomographyFrom4(tex, plane, &q.plane_H_tex)) {
    return InvalidArgumentError("render quad: no texture homography");
  }
  q.centre = centroid;
  for (int i = 0; i < 4; ++i) {
    q.radius = std::max(q.radius, (c[i] - centroid).norm());
  }
  q.tex_min_x = q.tex_max_x = quad.texture_px[0].x();
  q.tex_min_y = q.tex_max_y = quad.texture_px[0].y();
  for (int i = 1; i < 4; ++i) {
    q.tex_min_x = std::min(q.tex_min_x, quad.texture_px[i].x());
    q.tex_max_x = std::max(q.tex_max_x, quad.texture_px[i].x());
    q.tex_min_y = std::min(q.tex_min_y, quad.texture_px[i].y());
    q.tex_max_y = std::max(q.tex_max_y, quad.texture_px[i].y());
  }
  if (q.tex_max_x - q.tex_min_x > kMaxQuadTexels ||
      q.tex_max_y - q.tex_min_y > kMaxQuadTexels) {
    return InvalidArgumentError("render quad: texture region larger than " +
                                std::to_string(kMaxQuadTexels) + " texels");
  }
  quads_.push_back(q);
  return Status::Ok();
}

Status RenderModel::AddRectangle(const Eigen::Vector3d& origin_m,
                                 const Eigen::Vector3d& u_axis_m,
                                 const Eigen::Vector3d& v_axis_m, int texture) {
  if (texture < 0 || texture >= static_cast<int>(textures_.size())) {
    return InvalidArgumentError("render rectangle: unknown texture " +
                                std::to_string(texture));
  }
  const cv::Mat& t = textures_[texture].levels.front();
  return AddRectangle(origin_m, u_axis_m, v_axis_m, texture, 0.0, 0.0, t.cols,
                      t.rows);
}

Status RenderModel::AddRectangle(const Eigen::Vector3d& origin_m,
                                 const Eigen::Vector3d& u_axis_m,
                                 const Eigen::Vector3d& v_axis_m, int texture,
                                 double x0, double y0, double x1, double y1) {
  TexturedQuad q;
  q.texture = texture;
  q.corners_m = {origin_m, origin_m + u_axis_m, origin_m + u_axis_m + v_axis_m,
                 origin_m + v_axis_m};
  q.texture_px = {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0),
                  Eigen::Vector2d(x1, y1), Eigen::Vector2d(x0, y1)};
  return AddQuad(q);
}

size_t RenderModel::texture_bytes() const {
  size_t n = 0;
  for (const Texture& t : textures_) {
    for (const cv::Mat& m : t.levels) n += m.total() * m.elemSize();
  }
  return n;
}

bool RenderViewOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (!(near_m > 0.0) || !std::isfinite(near_m)) {
    return fail("near_m must be > 0");
  }
  if (!(far_m > near_m) || !std::isfinite(far_m)) {
    return fail("far_m must be > near_m");
  }
  if (!(mip_bias >= -4.0 && mip_bias <= 4.0)) {
    return fail("mip_bias must be in [-4, 4]");
  }
  for (double g : {sky_horizon_grey, sky_zenith_grey, ground_grey}) {
    if (!(g >= 0.0 && g <= 255.0)) {
      return fail("background grey levels must be in [0, 255]");
    }
  }
  return true;
}

Status CheckRenderCalibration(const StereoCalibration& calib) {
  if (!(calib.fx_px > 0.0) || !(calib.fy_px > 0.0) ||
      !std::isfinite(calib.fx_px) || !std::isfinite(calib.fy_px) ||
      !std::isfinite(calib.cx_px) || !std::isfinite(calib.cy_px)) {
    return InvalidArgumentError(
        "render calibration: fx, fy must be finite and > 0, cx, cy finite");
  }
  if (calib.width_px < 16 || calib.height_px < 16 || calib.width_px > 8192 ||
      calib.height_px > 8192) {
    return InvalidArgumentError(
        "render calibration: width and height must be in [16, 8192] px");
  }
  return Status::Ok();
}

// Draws quads into one view (image, inverse-depth buffer, labels).
class QuadRasterizer {
 public:
  QuadRasterizer(const StereoCalibration& calib,
                 const RenderViewOptions& options, cv::Mat* image,
                 cv::Mat* inv_depth, cv::Mat* labels)
      : calib_(calib),
        options_(options),
        image_(image),
        inv_depth_(inv_depth),
        labels_(labels) {
    k_ << calib.fx_px, 0.0, calib.cx_px, 0.0, calib.fy_px, calib.cy_px, 0.0,
        0.0, 1.0;
  }

  void DrawModel(const RenderModel& model, const Eigen::Isometry3d& cam_T_model,
                 int label) {
    const Eigen::Matrix3d r = cam_T_model.linear();
    const Eigen::Vector3d t = cam_T_model.translation();
    for (const RenderModel::Quad& q : model.quads_) {
      DrawQuad(q, model.textures_[q.source.texture], r, t, label);
    }
    work_.quads += model.quads_.size();
  }
  const RenderWork& work() const { return work_; }

 private:
  void DrawQuad(const RenderModel::Quad& q, const RenderModel::Texture& tex,
                const Eigen::Matrix3d& r, const Eigen::Vector3d& t, int label) {
    const double near = options_.near_m;
    const Eigen::Vector3d centre = r * q.centre + t;
    if (centre.z() + q.radius < near) return;
    if (centre.norm() - q.radius > options_.far_m) return;
    const int w = image_->cols, h = image_->rows;

    // Near-plane clipping (Sutherland-Hodgman, one plane): at most 5 corners.
    Eigen::Vector3d in[4], poly[8];
    for (int i = 0; i < 4; ++i) in[i] = r * q.source.corners_m[i] + t;
    int n = 0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d& a = in[i];
      const Eigen::Vector3d& b = in[(i + 1) % 4];
      const bool a_in = a.z() >= near, b_in = b.z() >= near;
      if (a_in) poly[n++] = a;
      if (a_in != b_in) {
        const double f = (near - a.z()) / (b.z() - a.z());
        Eigen::Vector3d p = a + f * (b - a);
        p.z() = near;
        poly[n++] = p;
      }
    }
    if (n < 3) return;

    // Projection and the image bounding box of the clipped polygon.
    double px[8], py[8];
    double min_x = std::numeric_limits<double>::infinity(), max_x = -min_x;
    double min_y = min_x, max_y = -min_x;
    for (int i = 0; i < n; ++i) {
      px[i] = calib_.fx_px * poly[i].x() / poly[i].z() + calib_.cx_px;
      py[i] = calib_.fy_px * poly[i].y() / poly[i].z() + calib_.cy_px;
      min_x = std::min(min_x, px[i]);
      max_x = std::max(max_x, px[i]);
      min_y = std::min(min_y, py[i]);
      max_y = std::max(max_y, py[i]);
    }
    if (max_x < 0.0 || max_y < 0.0 || min_x > w - 1 || min_y > h - 1) return;
    const int x0 = static_cast<int>(std::ceil(std::max(min_x, 0.0)));
    const int x1 = static_cast<int>(std::floor(std::min(max_x, w - 1.0)));
    const int y0 = static_cast<int>(std::ceil(std::max(min_y, 0.0)));
    const int y1 = static_cast<int>(std::floor(std::min(max_y, h - 1.0)));
    if (x0 > x1 || y0 > y1) return;

    // Plane depth: n_c . X = d, so 1 / z = (n_c . K^-1 (u, v, 1)) / d.
    const Eigen::Vector3d n_c = r * q.normal;
    const Eigen::Vector3d o_c = r * q.origin + t;
    const double d = n_c.dot(o_c);
    if (std::abs(d) < 1e-9) return;  // seen edge-on
    const double ia = n_c.x() / (calib_.fx_px * d);
    const double ib = n_c.y() / (calib_.fy_px * d);
    const double ic = (n_c.z() - n_c.x() * calib_.cx_px / calib_.fx_px -
                       n_c.y() * calib_.cy_px / calib_.fy_px) /
                      d;

    // Homography level-0 texel index -> image.
    Eigen::Matrix3d img_H_plane;
    img_H_plane.col(0) = r * q.e1;
    img_H_plane.col(1) = r * q.e2;
    img_H_plane.col(2) = o_c;
    const Eigen::Matrix3d img_H_tex = k_ * img_H_plane * q.plane_H_tex;
    if (!img_H_tex.allFinite() || std::abs(img_H_tex.determinant()) < 1e-300) {
      return;
    }
    const Eigen::Matrix3d tex_H_img = img_H_tex.inverse();

    // Mipmap level from the smallest texel-per-pixel scale at the corners of
    // the clipped polygon (its nearest part stays sharp).
    double min_scale = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d m = tex_H_img * Eigen::Vector3d(px[i], py[i], 1.0);
      if (std::abs(m.z()) < 1e-300) continue;
      const double u = m.x() / m.z(), v = m.y() / m.z();
      const double dudx = (tex_H_img(0, 0) - u * tex_H_img(2, 0)) / m.z();
      const double dudy = (tex_H_img(0, 1) - u * tex_H_img(2, 1)) / m.z();
      const double dvdx = (tex_H_img(1, 0) - v * tex_H_img(2, 0)) / m.z();
      const double dvdy = (tex_H_img(1, 1) - v * tex_H_img(2, 1)) / m.z();
      min_scale =
          std::min(min_scale, std::sqrt(std::abs(dudx * dvdy - dudy * dvdx)));
    }
    int level = 0;
    if (std::isfinite(min_scale) && min_scale > 0.0) {
      level = static_cast<int>(
          std::floor(std::log2(min_scale) + options_.mip_bias));
    }
    level =
        std::max(0, std::min(level, static_cast<int>(tex.levels.size()) - 1));
    const cv::Mat& src = tex.levels[level];
    const double scale = std::ldexp(1.0, level);

    // Source region: the quad's texels at this level plus a margin (beyond
    // it the border is replicated).
    const int margin = 3;
    const int rx0 = std::max(
        0, static_cast<int>(std::floor((q.tex_min_x - 0.5) / scale)) - margin);
    const int ry0 = std::max(
        0, static_cast<int>(std::floor((q.tex_min_y - 0.5) / scale)) - margin);
    const int rx1 = std::min(
        src.cols - 1,
        static_cast<int>(std::ceil((q.tex_max_x - 0.5) / scale)) + margin);
    const int ry1 = std::min(
        src.rows - 1,
        static_cast<int>(std::ceil((q.tex_max_y - 0.5) / scale)) + margin);
    if (rx0 > rx1 || ry0 > ry1) return;
    const cv::Rect src_roi(rx0, ry0, rx1 - rx0 + 1, ry1 - ry0 + 1);

    // level-0 index = scale * (roi index + roi origin); dst = image - (x0, y0).
    Eigen::Matrix3d tex_from_roi;
    tex_from_roi << scale, 0.0, scale * rx0, 0.0, scale, scale * ry0, 0.0, 0.0,
        1.0;
    Eigen::Matrix3d dst_from_img;
    dst_from_img << 1.0, 0.0, -x0, 0.0, 1.0, -y0, 0.0, 0.0, 1.0;
    const Eigen::Matrix3d dst_H_src = dst_from_img * img_H_tex * tex_from_roi;
    const Eigen::Matrix3d src_H_dst = dst_H_src.inverse();
    if (!src_H_dst.allFinite()) return;
    cv::Mat m(3, 3, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m.at<double>(i, j) = src_H_dst(i, j);
    }
    const cv::Size dst_size(x1 - x0 + 1, y1 - y0 + 1);
    ++work_.quads_drawn;
    work_.warped_px += static_cast<size_t>(dst_size.area());
    cv::warpPerspective(src(src_roi), warped_, m, dst_size,
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_REPLICATE);

    // Scanline composite inside the polygon with the depth test. A pixel is
    // inside if its centre is in [left, right) of the row's span (shared
    // edges of neighbouring quads are covered exactly once).
    for (int y = y0; y <= y1; ++y) {
      const double yc = y;
      double left = std::numeric_limits<double>::infinity(), right = -left;
      for (int i = 0; i < n; ++i) {
        const int j = (i + 1) % n;
        const double ya = py[i], yb = py[j];
        if ((ya <= yc && yc < yb) || (yb <= yc && yc < ya)) {
          const double x = px[i] + (yc - ya) * (px[j] - px[i]) / (yb - ya);
          left = std::min(left, x);
          right = std::max(right, x);
        }
      }
      if (!(left < right)) continue;
      const int xa =
          static_cast<int>(std::ceil(std::max(left, static_cast<double>(x0))));
      const int xb = static_cast<int>(std::min(
          std::ceil(std::min(right, x1 + 1.0)) - 1.0, static_cast<double>(x1)));
      if (xa > xb) continue;
      uint8_t* img_row = image_->ptr<uint8_t>(y);
      float* z_row = inv_depth_->ptr<float>(y);
      const uint8_t* w_row = warped_.ptr<uint8_t>(y - y0);
      uint8_t* l_row = labels_ != nullptr ? labels_->ptr<uint8_t>(y) : nullptr;
      const double row_c = ib * yc + ic;
      work_.tested_px += static_cast<size_t>(xb - xa + 1);
      for (int x = xa; x <= xb; ++x) {
        const float iz = static_cast<float>(ia * x + row_c);
        if (iz > z_row[x]) {
          ++work_.written_px;
          z_row[x] = iz;
          img_row[x] = w_row[x - x0];
          if (l_row != nullptr) l_row[x] = static_cast<uint8_t>(label);
        }
      }
    }
  }

  const StereoCalibration& calib_;
  const RenderViewOptions& options_;
  cv::Mat* image_;
  cv::Mat* inv_depth_;
  cv::Mat* labels_;
  Eigen::Matrix3d k_;
  cv::Mat warped_;  // scratch
  RenderWork work_;
};

StatusOr<cv::Mat> RenderView(const std::vector<PlacedModel>& models,
                             const Eigen::Isometry3d& world_T_camera,
                             const StereoCalibration& calib,
                             const RenderViewOptions& options, cv::Mat* labels,
                             RenderWork* work) {
  std::string error;
  if (!options.IsValid(&error)) {
    return InvalidArgumentError("render option: " + error);
  }
  PGLOC_RETURN_IF_ERROR(CheckRenderCalibration(calib));
  if (!world_T_camera.matrix().allFinite()) {
    return InvalidArgumentError("render: non-finite camera pose");
  }
  for (const PlacedModel& m : models) {
    if (m.model == nullptr) return InvalidArgumentError("render: null model");
    if (m.label < 0 || m.label > 255) {
      return InvalidArgumentError("render: model label must be in [0, 255]");
    }
    if (!m.world_T_model.matrix().allFinite()) {
      return InvalidArgumentError("render: non-finite model pose");
    }
  }
  const int w = calib.width_px, h = calib.height_px;
  cv::Mat image(h, w, CV_8UC1);
  cv::Mat inv_depth(h, w, CV_32FC1, cv::Scalar(0.0f));
  if (labels != nullptr) labels->create(h, w, CV_8UC1);
  if (labels != nullptr) labels->setTo(cv::Scalar(0));

  // Background by the elevation of each pixel's ray (world z up).
  const Eigen::Matrix3d r_wc = world_T_camera.linear();
  const double m0 = r_wc(2, 0), m1 = r_wc(2, 1), m2 = r_wc(2, 2);
  const int ground = static_cast<int>(options.ground_grey + 0.5);
  for (int y = 0; y < h; ++y) {
    const double ry = (y - calib.cy_px) / calib.fy_px;
    uint8_t* row = image.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const double rx = (x - calib.cx_px) / calib.fx_px;
      const double dz = m0 * rx + m1 * ry + m2;
      if (dz <= 0.0) {
        row[x] = static_cast<uint8_t>(ground);
        continue;
      }
      const double sin_el = dz / std::sqrt(rx * rx + ry * ry + 1.0);
      const double g =
          options.sky_horizon_grey +
          (options.sky_zenith_grey - options.sky_horizon_grey) * sin_el;
      row[x] = static_cast<uint8_t>(std::min(255.0, std::max(0.0, g)) + 0.5);
    }
  }

  const Eigen::Isometry3d camera_T_world = world_T_camera.inverse();
  QuadRasterizer raster(calib, options, &image, &inv_depth, labels);
  for (const PlacedModel& m : models) {
    raster.DrawModel(*m.model, camera_T_world * m.world_T_model, m.label);
  }
  if (work != nullptr) *work = raster.work();
  return image;
}

}  // namespace pgloc
