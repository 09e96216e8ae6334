#include "vo/circle_matcher.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <utility>

namespace pgloc {
namespace {

int DescriptorSsd(const Descriptor& a, const Descriptor& b) {
  int sum = 0;
  for (int i = 0; i < kDescriptorBytes; ++i) {
    const int d = static_cast<int>(a[i]) - static_cast<int>(b[i]);
    sum += d * d;
  }
  return sum;
}

struct Best {
  int index = -1;
  int cost = INT_MAX;
};

// Lowest-SAD feature of class c with u in [u0, u1], v in [v0, v1]; ties go to
// the first visited, which is deterministic.
Best FindBest(const FeatureIndex& index, FeatureClass c, int u0, int u1, int v0,
              int v1, const Descriptor& d) {
  Best best;
  index.ForEach(c, u0, u1, v0, v1, [&](int id, const Descriptor& other) {
    const int cost = DescriptorSad(d, other);
    if (cost < best.cost) {
      best.cost = cost;
      best.index = id;
    }
  });
  return best;
}

// Sub-pixel offset of the minimum of a parabola through (-1, cm), (0, c0),
// (1, cp); 0 when the costs are not convex.
double ParabolaOffset(int cm, int c0, int cp) {
  const double den = static_cast<double>(cm) - 2.0 * c0 + cp;
  if (den <= 0.0) return 0.0;
  const double off = 0.5 * (cm - cp) / den;
  return std::max(-1.0, std::min(1.0, off));
}

// Position in `image` where the descriptor best reproduces `ref`: the best
// integer pixel of the 3x3 neighbourhood of (u, v), then a parabola fit in u
// and v separately (libviso2's pixel + sub-pixel refinement). SSD instead
// of SAD because it is locally quadratic, which is what the parabola models.
Eigen::Vector2d Refine(const ImageFeatures& image, int u, int v,
                       const Descriptor& ref) {
  Descriptor d;
  auto cost_at = [&](int cu, int cv, int* cost) {
    if (!ComputeDescriptor(image.sobel_u, image.sobel_v, cu, cv, &d)) {
      return false;
    }
    *cost = DescriptorSsd(ref, d);
    return true;
  };
  int bu = u, bv = v, best = INT_MAX;
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      int c;
      if (cost_at(u + du, v + dv, &c) && c < best) {
        best = c;
        bu = u + du;
        bv = v + dv;
      }
    }
  }
  if (best == INT_MAX) return Eigen::Vector2d(u, v);
  int cl, cr, ct, cb;
  if (!cost_at(bu - 1, bv, &cl) || !cost_at(bu + 1, bv, &cr) ||
      !cost_at(bu, bv - 1, &ct) || !cost_at(bu, bv + 1, &cb)) {
    return Eigen::Vector2d(bu, bv);
  }
  return Eigen::Vector2d(bu + ParabolaOffset(cl, best, cr),
                         bv + ParabolaOffset(ct, best, cb));
}

}  // namespace

bool CircleMatcherOptions::IsValid(std::string* error) const {
  if (window_px < 2 || window_px > 4000) {
    *error = "circle matcher: window_px must be in [2, 4000]";
    return false;
  }
  if (!(epipolar_tolerance_px >= 0.0 && epipolar_tolerance_px <= 20.0)) {
    *error = "circle matcher: epipolar_tolerance_px must be in [0, 20]";
    return false;
  }
  if (max_disparity_px < 1 || max_disparity_px > 4000) {
    *error = "circle matcher: max_disparity_px must be in [1, 4000]";
    return false;
  }
  if (cell_size_px < 4 || cell_size_px > 1000) {
    *error = "circle matcher: cell_size_px must be in [4, 1000]";
    return false;
  }
  if (neighbour_radius_px < 0 || neighbours_max < 2 ||
      !(consistency_tolerance_px > 0.0)) {
    *error =
        "circle matcher: neighbour_radius_px must be >= 0, neighbours_max >= "
        "2 and consistency_tolerance_px > 0";
    return false;
  }
  if (bucket_size_px < 0 || max_matches_per_bucket < 0 ||
      (bucket_size_px > 0) != (max_matches_per_bucket > 0)) {
    *error =
        "circle matcher: set both bucket_size_px and max_matches_per_bucket "
        "(> 0), or neither";
    return false;
  }
  return true;
}

FeatureIndex::FeatureIndex(const ImageFeatures& features, int cell_size_px)
    : features_(&features), cell_(std::max(cell_size_px, 1)) {
  nu_ = std::max(1, (features.width_px + cell_ - 1) / cell_);
  nv_ = std::max(1, (features.height_px + cell_ - 1) / cell_);
  const int cells = nu_ * nv_;
  const std::vector<Feature>& f = features.features;
  auto cell_of = [this](const Feature& g) {
    const int cu = std::min(std::max(g.u_px, 0) / cell_, nu_ - 1);
    const int cv = std::min(std::max(g.v_px, 0) / cell_, nv_ - 1);
    return cv * nu_ + cu;
  };
  // Counting sort by cell keeps feature order inside a cell.
  for (int k = 0; k < kNumFeatureClasses; ++k) {
    start_[k].assign(cells + 1, 0);
  }
  for (const Feature& g : f) {
    ++start_[static_cast<int>(g.feature_class)][cell_of(g) + 1];
  }
  std::array<std::vector<int>, kNumFeatureClasses> fill;
  for (int k = 0; k < kNumFeatureClasses; ++k) {
    for (int c = 0; c < cells; ++c) start_[k][c + 1] += start_[k][c];
    entries_[k].resize(start_[k][cells]);
    fill[k].assign(start_[k].begin(), start_[k].end() - 1);
  }
  for (int i = 0; i < static_cast<int>(f.size()); ++i) {
    const int k = static_cast<int>(f[i].feature_class);
    entries_[k][fill[k][cell_of(f[i])]++] =
        Entry{f[i].u_px, f[i].v_px, i, f[i].descriptor};
  }
}

CircleMatcher::CircleMatcher(const CircleMatcherOptions& options)
    : options_(options) {}

std::vector<StereoMatch> CircleMatcher::MatchRange(
    const FeatureIndex& prev_left, const FeatureIndex& prev_right,
    const FeatureIndex& cur_left, const FeatureIndex& cur_right, int first,
    int last) const {
  std::vector<StereoMatch> out;
  const ImageFeatures& pl = prev_left.features();
  const ImageFeatures& pr = prev_right.features();
  const ImageFeatures& cl = cur_left.features();
  const ImageFeatures& cr = cur_right.features();
  if (pl.width_px != cl.width_px || pl.height_px != cl.height_px ||
      pr.width_px != cl.width_px || pr.height_px != cl.height_px ||
      cr.width_px != cl.width_px || cr.height_px != cl.height_px) {
    return out;
  }
  const int half = options_.window_px / 2;
  const int epi = static_cast<int>(std::floor(options_.epipolar_tolerance_px));
  const int max_d = options_.max_disparity_px;
  first = std::max(first, 0);
  last = std::min<int>(last, cl.features.size());
  for (int i = first; i < last; ++i) {
    const Feature& a = cl.features[i];
    const FeatureClass c = a.feature_class;
    const Best b1 = FindBest(prev_left, c, a.u_px - half, a.u_px + half,
                             a.v_px - half, a.v_px + half, a.descriptor);
    if (b1.index < 0) continue;
    const Feature& f1 = pl.features[b1.index];
    // Right image: u_right = u_left - disparity, disparity in [0, max].
    const Best b2 = FindBest(prev_right, c, f1.u_px - max_d, f1.u_px,
                             f1.v_px - epi, f1.v_px + epi, f1.descriptor);
    if (b2.index < 0) continue;
    const Feature& f2 = pr.features[b2.index];
    const Best b3 = FindBest(cur_right, c, f2.u_px - half, f2.u_px + half,
                             f2.v_px - half, f2.v_px + half, f2.descriptor);
    if (b3.index < 0) continue;
    const Feature& f3 = cr.features[b3.index];
    const Best b4 = FindBest(cur_left, c, f3.u_px, f3.u_px + max_d,
                             f3.v_px - epi, f3.v_px + epi, f3.descriptor);
    if (b4.index != i) continue;  // the circle does not close
    StereoMatch m;
    m.cur_left_index = i;
    m.cost = b1.cost + b2.cost + b3.cost + b4.cost;
    m.cur_left = Eigen::Vector2d(a.u_px, a.v_px);
    if (options_.subpixel) {
      m.prev_left = Refine(pl, f1.u_px, f1.v_px, a.descriptor);
      m.prev_right = Refine(pr, f2.u_px, f2.v_px, a.descriptor);
      m.cur_right = Refine(cr, f3.u_px, f3.v_px, a.descriptor);
    } else {
      m.prev_left = Eigen::Vector2d(f1.u_px, f1.v_px);
      m.prev_right = Eigen::Vector2d(f2.u_px, f2.v_px);
      m.cur_right = Eigen::Vector2d(f3.u_px, f3.v_px);
    }
    out.push_back(m);
  }
  return out;
}

std::vector<StereoMatch> CircleMatcher::RemoveOutliers(
    std::vector<StereoMatch> matches, int width_px, int height_px) const {
  const int r = options_.neighbour_radius_px;
  if (r <= 0 || matches.size() < 3 || width_px <= 0 || height_px <= 0) {
    return matches;
  }
  const int nu = (width_px + r - 1) / r, nv = (height_px + r - 1) / r;
  auto cell_of = [&](const StereoMatch& m, int* cu, int* cv) {
    *cu = std::min(std::max(static_cast<int>(m.cur_left.x()) / r, 0), nu - 1);
    *cv = std::min(std::max(static_cast<int>(m.cur_left.y()) / r, 0), nv - 1);
  };
  std::vector<std::vector<int>> grid(static_cast<size_t>(nu) * nv);
  for (int i = 0; i < static_cast<int>(matches.size()); ++i) {
    int cu, cv;
    cell_of(matches[i], &cu, &cv);
    grid[static_cast<size_t>(cv) * nu + cu].push_back(i);
  }
  const double tol = options_.consistency_tolerance_px;
  const double r2 = static_cast<double>(r) * r;
  auto consistent = [tol](const StereoMatch& a, const StereoMatch& b) {
    const double da_prev = a.prev_left.x() - a.prev_right.x();
    const double db_prev = b.prev_left.x() - b.prev_right.x();
    const double da_cur = a.cur_left.x() - a.cur_right.x();
    const double db_cur = b.cur_left.x() - b.cur_right.x();
    const Eigen::Vector2d fa = a.cur_left - a.prev_left;
    const Eigen::Vector2d fb = b.cur_left - b.prev_left;
    return std::abs(da_prev - db_prev) <= tol &&
           std::abs(da_cur - db_cur) <= tol &&
           (fa - fb).cwiseAbs().maxCoeff() <= tol;
  };
  std::vector<char> keep(matches.size(), 1);
  std::vector<std::pair<double, int>> near;
  for (int i = 0; i < static_cast<int>(matches.size()); ++i) {
    const StereoMatch& m = matches[i];
    int cu, cv;
    cell_of(m, &cu, &cv);
    near.clear();
    for (int gv = std::max(cv - 1, 0); gv <= std::min(cv + 1, nv - 1); ++gv) {
      for (int gu = std::max(cu - 1, 0); gu <= std::min(cu + 1, nu - 1); ++gu) {
        for (int j : grid[static_cast<size_t>(gv) * nu + gu]) {
          if (j == i) continue;
          const double d2 = (matches[j].cur_left - m.cur_left).squaredNorm();
          if (d2 <= r2) near.emplace_back(d2, j);
        }
      }
    }
    if (near.size() < 2) continue;
    const size_t k = std::min<size_t>(options_.neighbours_max, near.size());
    // The k nearest as a set ((distance, index) pairs are unique, so the set
    // is well defined); their order does not matter for the vote.
    if (k < near.size()) {
      std::nth_element(near.begin(), near.begin() + k, near.end());
    }
    size_t support = 0;
    for (size_t n = 0; n < k; ++n) {
      if (consistent(m, matches[near[n].second])) ++support;
    }
    if (2 * support < k) keep[i] = 0;
  }
  std::vector<StereoMatch> kept;
  kept.reserve(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    if (keep[i]) kept.push_back(matches[i]);
  }
  return kept;
}

std::vector<StereoMatch> CircleMatcher::PostProcess(
    std::vector<StereoMatch> matches, int width_px, int height_px) const {
  return Bucket(RemoveOutliers(std::move(matches), width_px, height_px),
                width_px, height_px);
}

std::vector<StereoMatch> CircleMatcher::Bucket(std::vector<StereoMatch> matches,
                                               int width_px,
                                               int height_px) const {
  const int size = options_.bucket_size_px;
  const int per_bucket = options_.max_matches_per_bucket;
  if (size <= 0 || per_bucket <= 0 || width_px <= 0 || height_px <= 0) {
    return matches;
  }
  const int nu = (width_px + size - 1) / size;
  const int nv = (height_px + size - 1) / size;
  std::vector<std::vector<int>> buckets(static_cast<size_t>(nu) * nv);
  for (int i = 0; i < static_cast<int>(matches.size()); ++i) {
    const int bu = std::min(
        std::max(static_cast<int>(matches[i].cur_left.x()) / size, 0), nu - 1);
    const int bv = std::min(
        std::max(static_cast<int>(matches[i].cur_left.y()) / size, 0), nv - 1);
    buckets[static_cast<size_t>(bv) * nu + bu].push_back(i);
  }
  std::vector<char> keep(matches.size(), 0);
  for (std::vector<int>& b : buckets) {
    std::stable_sort(b.begin(), b.end(), [&matches](int x, int y) {
      return matches[x].cost < matches[y].cost;
    });
    for (int k = 0; k < std::min<int>(per_bucket, b.size()); ++k) {
      keep[b[k]] = 1;
    }
  }
  std::vector<StereoMatch> kept;
  kept.reserve(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    if (keep[i]) kept.push_back(matches[i]);
  }
  return kept;
}

std::vector<StereoMatch> CircleMatcher::Match(
    const ImageFeatures& prev_left, const ImageFeatures& prev_right,
    const ImageFeatures& cur_left, const ImageFeatures& cur_right) const {
  const FeatureIndex pl(prev_left, options_.cell_size_px);
  const FeatureIndex pr(prev_right, options_.cell_size_px);
  const FeatureIndex cl(cur_left, options_.cell_size_px);
  const FeatureIndex cr(cur_right, options_.cell_size_px);
  return PostProcess(
      MatchRange(pl, pr, cl, cr, 0, static_cast<int>(cur_left.features.size())),
      cur_left.width_px, cur_left.height_px);
}

}  // namespace pgloc
