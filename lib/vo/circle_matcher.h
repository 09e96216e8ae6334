// libviso2's "circle" matching of features across two stereo pairs:
// current left -> previous left (M x M window) -> previous right (epipolar
// line) -> current right (M x M window) -> current left (epipolar line). A
// match is accepted only when the circle comes back to the feature it
// started from. Window searches go through a grid index per image and class.
#ifndef PGLOC_VO_CIRCLE_MATCHER_H_
#define PGLOC_VO_CIRCLE_MATCHER_H_

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "vo/features.h"

namespace pgloc {

struct CircleMatcherOptions {
  // M: side of the square window (centred on the same position) for the
  // previous-left and current-right searches, px.
  int window_px = 200;
  // Left/right matches must lie on the same row within this tolerance, px.
  double epipolar_tolerance_px = 1.0;
  // Disparity u_left - u_right is searched in [0, max_disparity_px], px.
  int max_disparity_px = 160;
  // Side of a grid-index cell; only affects speed, px.
  int cell_size_px = 32;
  // Refine the previous-left, previous-right and current-right positions to
  // sub-pixel precision by a parabola through the descriptor SSD around the
  // integer match, relative to the current-left descriptor.
  bool subpixel = true;
  // Outlier removal after libviso2 (which uses Delaunay neighbours): a
  // match is dropped when fewer than half of its (up to) neighbours_max
  // nearest matches within neighbour_radius_px agree with its disparities
  // and flow within consistency_tolerance_px. Matches with fewer than two
  // neighbours are kept (nothing to compare with). radius 0 = off.
  int neighbour_radius_px = 25;           // px
  int neighbours_max = 8;                 // count
  double consistency_tolerance_px = 3.0;  // px
  // Match bucketing: keep at most max_matches_per_bucket (lowest cost) per
  // bucket_size_px square of the current left image; 0 = off. px.
  int bucket_size_px = 0;
  int max_matches_per_bucket = 0;  // count

  bool IsValid(std::string* error) const;
};

// One closed circle: the same scene point in the four images, (u, v) px.
struct StereoMatch {
  Eigen::Vector2d prev_left = Eigen::Vector2d::Zero();
  Eigen::Vector2d prev_right = Eigen::Vector2d::Zero();
  Eigen::Vector2d cur_left = Eigen::Vector2d::Zero();
  Eigen::Vector2d cur_right = Eigen::Vector2d::Zero();
  int cur_left_index = -1;  // index into the current left features
  int cost = 0;             // sum of the four descriptor SADs
};

// Grid index over the features of one image, one grid per class. Refers to
// the ImageFeatures it was built from, which must outlive it.
class FeatureIndex {
 public:
  FeatureIndex(const ImageFeatures& features, int cell_size_px);

  const ImageFeatures& features() const { return *features_; }

  // Calls visit(i, descriptor) for each feature i of class c with u in
  // [u0, u1] and v in [v0, v1] (inclusive), in increasing cell then index
  // order.
  template <typename Visit>
  void ForEach(FeatureClass c, int u0, int u1, int v0, int v1,
               Visit&& visit) const {
    const int k = static_cast<int>(c);
    const int cu0 = std::min(std::max(u0, 0) / cell_, nu_ - 1);
    const int cv0 = std::min(std::max(v0, 0) / cell_, nv_ - 1);
    const int cu1 = std::min(std::max(u1, 0) / cell_, nu_ - 1);
    const int cv1 = std::min(std::max(v1, 0) / cell_, nv_ - 1);
    const std::vector<Entry>& e = entries_[k];
    for (int cv = cv0; cv <= cv1; ++cv) {
      const int row = cv * nu_;
      // The cells of one grid row are contiguous in entries_.
      const int end = start_[k][row + cu1 + 1];
      for (int i = start_[k][row + cu0]; i < end; ++i) {
        const Entry& g = e[i];
        if (g.u >= u0 && g.u <= u1 && g.v >= v0 && g.v <= v1) {
          visit(g.id, g.descriptor);
        }
      }
    }
  }

 private:
  // Copies of the features, sorted by cell, so that a search streams
  // through memory.
  struct Entry {
    int u;
    int v;
    int id;
    Descriptor descriptor;
  };
  const ImageFeatures* features_;
  int cell_;
  int nu_;
  int nv_;
  // Per class: entries sorted by cell (row-major), and each cell's first.
  std::array<std::vector<int>, kNumFeatureClasses> start_;
  std::array<std::vector<Entry>, kNumFeatureClasses> entries_;
};

class CircleMatcher {
 public:
  explicit CircleMatcher(const CircleMatcherOptions& options);

  // All closed circles, bucketed when the options ask for it. The four
  // images must have the same size (else no matches).
  std::vector<StereoMatch> Match(const ImageFeatures& prev_left,
                                 const ImageFeatures& prev_right,
                                 const ImageFeatures& cur_left,
                                 const ImageFeatures& cur_right) const;

  // Circles starting at current-left features [first, last), unprocessed,
  // in feature order: concatenating ranges equals one call on the whole
  // range, so the work can be split across threads.
  std::vector<StereoMatch> MatchRange(const FeatureIndex& prev_left,
                                      const FeatureIndex& prev_right,
                                      const FeatureIndex& cur_left,
                                      const FeatureIndex& cur_right, int first,
                                      int last) const;

  // Neighbour-consistency outlier removal only.
  std::vector<StereoMatch> RemoveOutliers(std::vector<StereoMatch> matches,
                                          int width_px, int height_px) const;

  // Neighbour-consistency outlier removal, then bucketing (each as the
  // options ask); keeps the order of the survivors.
  std::vector<StereoMatch> PostProcess(std::vector<StereoMatch> matches,
                                       int width_px, int height_px) const;

  const CircleMatcherOptions& options() const { return options_; }

 private:
  std::vector<StereoMatch> Bucket(std::vector<StereoMatch> matches,
                                  int width_px, int height_px) const;

  CircleMatcherOptions options_;
};

}  // namespace pgloc

#endif  // PGLOC_VO_CIRCLE_MATCHER_H_
