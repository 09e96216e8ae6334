// A minimal renderer for scenes of textured planar quads, used to synthesise
// rectified stereo images with exact ground truth.
//
// Every visible quad is drawn through the exact homography texture -> image
// of its plane: the quad is clipped against a near plane in the camera frame
// (so quads that cross the camera plane render correctly), projected, its
// image bounding box (ROI) is filled with cv::warpPerspective from the
// texture's mipmap level that best matches the local scale, and the pixels
// inside the projected polygon are composited with a z-buffer (inverse depth
// is affine in the pixel coordinates of a plane, so the depth test is exact,
// also for intersecting quads). Where nothing is drawn the background is sky
// (above the horizon, by the viewing ray's elevation in the world frame, z
// up) or a flat ground grey.
//
// Conventions: camera frame is OpenCV's (x right, y down, z forward), pixel
// (c, r) has its centre at image coordinates (c, r) (OpenCV), and a pinhole
// maps a camera point (x, y, z) to (fx x / z + cx, fy y / z + cy). Texture
// coordinates are continuous texel units of the level-0 texture: texel (c, r)
// covers [c, c + 1) x [r, r + 1), so (0, 0) is the outer corner of the first
// texel and (width, height) that of the last.
#ifndef PGLOC_SIM_RENDER_MODEL_H_
#define PGLOC_SIM_RENDER_MODEL_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/status.h"
#include "core/stereo_sequence.h"

namespace pgloc {

// One planar convex quad with the texture region mapped onto it.
struct TexturedQuad {
  // m, corners in the model frame, in order around the quad (either
  // direction); coplanar (to 1e-6 of the quad size) and convex.
  std::array<Eigen::Vector3d, 4> corners_m;
  // texels, level-0 texture coordinates of the four corners (see the file
  // comment). The map texture -> quad is the homography through these four
  // correspondences (an affine map when both are parallelograms).
  std::array<Eigen::Vector2d, 4> texture_px;
  int texture = -1;  // -, index returned by RenderModel::AddTexture
};

// A rigid set of textured quads with their textures (a static scene, or a
// moving object placed with a pose at render time).
class RenderModel {
 public:
  // Mipmap levels kept per texture (level k is level 0 reduced k times by
  // cv::pyrDown, i.e. Gaussian-filtered and subsampled by 2^k).
  static constexpr int kMaxLevels = 6;
  // Largest texture side a quad may span, texels (warpPerspective keeps
  // source coordinates in 16-bit integers).
  static constexpr int kMaxQuadTexels = 16384;

  // Adds an 8-bit single-channel texture (the pixels are shared, not copied:
  // do not modify them afterwards) and returns its index. Fails on an empty
  // or non-CV_8UC1 image.
  StatusOr<int> AddTexture(const cv::Mat& grey);
  // Adds a quad; fails (adding nothing) if the texture index is unknown, the
  // corners are not finite, degenerate, non-planar or not convex, or the
  // texture region spans more than kMaxQuadTexels texels.
  Status AddQuad(const TexturedQuad& quad);
  // A rectangle textured with the whole texture: texture (0, 0) at `origin`,
  // texture x along `u_axis` (the full width), texture y along `v_axis` (the
  // full height). To read a texture the right way round from one side, put
  // `origin` at the top left as seen from there, u to the right and v down.
  Status AddRectangle(const Eigen::Vector3d& origin_m,
                      const Eigen::Vector3d& u_axis_m,
                      const Eigen::Vector3d& v_axis_m, int texture);
  // The same with the texture sub-rectangle [x0, x1) x [y0, y1) (texels).
  Status AddRectangle(const Eigen::Vector3d& origin_m,
                      const Eigen::Vector3d& u_axis_m,
                      const Eigen::Vector3d& v_axis_m, int texture, double x0,
                      double y0, double x1, double y1);

  size_t num_quads() const { return quads_.size(); }
  size_t num_textures() const { return textures_.size(); }
  // Bytes of texture pixels (all mipmap levels).
  size_t texture_bytes() const;

 private:
  friend class QuadRasterizer;

  struct Texture {
    std::vector<cv::Mat> levels;  // level 0 first
  };
  struct Quad {
    TexturedQuad source;
    Eigen::Vector3d origin;  // m, plane frame: corner 0, orthonormal axes
    Eigen::Vector3d e1, e2, normal;
    // Level-0 texel index coordinates (texture_px - 0.5) -> plane (e1, e2)
    // coordinates, m.
    Eigen::Matrix3d plane_H_tex;
    Eigen::Vector3d centre;  // m, bounding sphere
    double radius = 0.0;
    double tex_min_x = 0.0, tex_min_y = 0.0;  // texels, level-0 extent
    double tex_max_x = 0.0, tex_max_y = 0.0;
  };

  std::vector<Texture> textures_;
  std::vector<Quad> quads_;
};

// A model placed in the world for one rendering.
struct PlacedModel {
  const RenderModel* model = nullptr;
  Eigen::Isometry3d world_T_model = Eigen::Isometry3d::Identity();
  int label = 0;  // -, 0-255, written to the label image where the model is
                  // the visible surface (0 = also the background's label)
};

struct RenderViewOptions {
  double near_m = 0.5;    // m, near clipping plane (camera z)
  double far_m = 250.0;   // m, quads entirely further away are not drawn
  double mip_bias = 0.5;  // -, added to log2(texels per pixel) before
                          // rounding down to a mipmap level (0 = sharpest
                          // level that does not minify, 1 = one level
                          // blurrier)
  double sky_horizon_grey = 205.0;  // grey level of the sky at the horizon
  double sky_zenith_grey = 150.0;   // grey level of the sky straight up
  double ground_grey = 95.0;  // grey level below the horizon where nothing
                              // is drawn

  bool IsValid(std::string* error) const;
};

// What one RenderView did, counted (deterministic, unlike its run time):
// tests bound the work per frame instead of timing it, so culling or
// clipping that stops working fails a test on any machine.
struct RenderWork {
  size_t quads = 0;        // quads considered (all of every placed model)
  size_t quads_drawn = 0;  // quads that survived culling and were warped
  size_t warped_px = 0;    // pixels warpPerspective produced (bounding boxes)
  size_t tested_px = 0;    // pixels inside a quad, depth-tested
  size_t written_px = 0;   // pixels that passed the depth test
  void Add(const RenderWork& o) {
    quads += o.quads;
    quads_drawn += o.quads_drawn;
    warped_px += o.warped_px;
    tested_px += o.tested_px;
    written_px += o.written_px;
  }
};

// Renders the placed models seen by a pinhole camera at world_T_camera
// (camera axes as OpenCV's) with calib's fx, fy, cx, cy, width and height
// (both > 0). Noise free, CV_8UC1. labels (optional) receives a CV_8UC1
// image of the visible model's label per pixel. Fails on bad options or
// calibration. work (optional) receives the counts of what was drawn.
StatusOr<cv::Mat> RenderView(const std::vector<PlacedModel>& models,
                             const Eigen::Isometry3d& world_T_camera,
                             const StereoCalibration& calib,
                             const RenderViewOptions& options, cv::Mat* labels,
                             RenderWork* work = nullptr);

// Checks calib's intrinsics for RenderView (finite, fx, fy > 0, width,
// height in [16, 8192]).
Status CheckRenderCalibration(const StereoCalibration& calib);

}  // namespace pgloc

#endif  // PGLOC_SIM_RENDER_MODEL_H_
