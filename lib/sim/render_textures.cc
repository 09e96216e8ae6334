#include "sim/render_textures.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "common/angles.h"

namespace pgloc {
namespace {

float Smooth(double f) { return static_cast<float>(f * f * (3.0 - 2.0 * f)); }

// Grey level clamped to [0, 255].
double Grey(double v) { return std::min(255.0, std::max(0.0, v)); }

// A grey level that contrasts with `background` by at least `min_diff`.
double Contrasting(double background, double min_diff, Rng* rng) {
  for (int i = 0; i < 8; ++i) {
    const double v = rng->Uniform(0.0, 255.0);
    if (std::abs(v - background) >= min_diff) return v;
  }
  return background > 127.0 ? 20.0 : 235.0;
}

// Hash of a cell index pair, for per-cell shades that do not depend on the
// order in which a strip is generated.
double CellUniform(uint64_t seed, int64_t i, int64_t j) {
  uint64_t state = seed ^ (static_cast<uint64_t>(i) * 0x9E3779B97F4A7C15ULL) ^
                   (static_cast<uint64_t>(j) * 0xC2B2AE3D27D4EB4FULL);
  const uint64_t h = SplitMix64(&state);
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// Float canvas addressed in metres: x to the right from the left edge, z up
// from the bottom edge (facades, cars) or y down from the top.
class Canvas {
 public:
  Canvas(int width_px, int height_px, double texel_m, double fill)
      : f_(height_px, width_px, CV_32FC1, cv::Scalar(fill)), t_(texel_m) {}

  cv::Mat& mat() { return f_; }
  double width_m() const { return f_.cols * t_; }
  double height_m() const { return f_.rows * t_; }
  double texel() const { return t_; }
  int Px(double m) const { return static_cast<int>(std::lround(m / t_)); }

  // Filled rectangle [x0, x1] x [z0, z1] (z up from the bottom).
  void RectZ(double x0, double z0, double x1, double z1, double v) {
    const int c0 = Px(std::min(x0, x1)), c1 = Px(std::max(x0, x1));
    const int r0 = f_.rows - Px(std::max(z0, z1));
    const int r1 = f_.rows - Px(std::min(z0, z1));
    cv::rectangle(f_,
                  cv::Rect(c0, r0, std::max(1, c1 - c0), std::max(1, r1 - r0)),
                  cv::Scalar(Grey(v)), cv::FILLED);
  }
  // Rectangle outline of thickness th (m).
  void FrameZ(double x0, double z0, double x1, double z1, double th, double v) {
    RectZ(x0, z0, x1, z0 + th, v);
    RectZ(x0, z1 - th, x1, z1, v);
    RectZ(x0, z0, x0 + th, z1, v);
    RectZ(x1 - th, z0, x1, z1, v);
  }
  cv::Point PtZ(double x, double z) const {
    return cv::Point(Px(x), f_.rows - Px(z));
  }
  void EllipseZ(double x, double z, double rx, double rz, double angle_deg,
                double v) {
    cv::ellipse(f_, PtZ(x, z),
                cv::Size(std::max(1, Px(rx)), std::max(1, Px(rz))), angle_deg,
                0.0, 360.0, cv::Scalar(Grey(v)), cv::FILLED);
  }
  void CircleZ(double x, double z, double r, double v) {
    cv::circle(f_, PtZ(x, z), std::max(1, Px(r)), cv::Scalar(Grey(v)),
               cv::FILLED);
  }
  void LineZ(double x0, double z0, double x1, double z1, double th, double v) {
    cv::line(f_, PtZ(x0, z0), PtZ(x1, z1), cv::Scalar(Grey(v)),
             std::max(1, Px(th)));
  }
  // Text with its baseline at (x, z), letters `height_m` tall, squeezed to
  // fit `max_width_m`.
  void TextZ(const std::string& text, double x, double z, double height_m,
             double max_width_m, double v, int font) {
    int base = 0;
    const cv::Size s1 = cv::getTextSize(text, font, 1.0, 1, &base);
    if (s1.height <= 0 || s1.width <= 0) return;
    double scale = height_m / t_ / s1.height;
    const double w_px = s1.width * scale;
    if (w_px > max_width_m / t_) scale *= max_width_m / t_ / w_px;
    if (scale * s1.height < 4.0) return;  // too small to be legible
    const int thickness = std::max(1, static_cast<int>(scale * 1.8));
    cv::putText(f_, text, PtZ(x, z), font, scale, cv::Scalar(Grey(v)),
                thickness);
  }
  // Multi-scale value noise, cells in metres.
  void Noise(double cell_m, float amplitude, Rng* rng) {
    const double cell = std::max(1.0, cell_m / t_);
    LatticeNoise(f_.rows, f_.cols, cell, rng).AddTo(&f_, 0, amplitude);
  }
  cv::Mat ToGrey() const {
    cv::Mat out;
    f_.convertTo(out, CV_8UC1);  // rounds and saturates
    return out;
  }

 private:
  cv::Mat f_;
  double t_;
};

// Blobs (stains, graffiti) with soft edges added to the canvas.
void AddBlobs(Canvas* c, int count, double z_max, double size_max_m, Rng* rng) {
  cv::Mat layer(c->mat().size(), CV_32FC1, cv::Scalar(0.0f));
  for (int i = 0; i < count; ++i) {
    const double x = rng->Uniform(0.0, c->width_m());
    const double z = rng->Uniform(0.0, std::min(z_max, c->height_m()));
    const double rx = rng->Uniform(0.1, size_max_m);
    const double rz = rng->Uniform(0.1, size_max_m);
    const double a = rng->Uniform(0.0, 180.0);
    const double v = rng->Uniform(-60.0, 60.0);
    cv::ellipse(layer, c->PtZ(x, z),
                cv::Size(std::max(1, c->Px(rx)), std::max(1, c->Px(rz))), a,
                0.0, 360.0, cv::Scalar(v), cv::FILLED);
  }
  cv::GaussianBlur(layer, layer, cv::Size(0, 0), 1.2);
  c->mat() += layer;
}

// One window: frame, glass with a reflection, optional mullions and curtain.
void DrawWindow(Canvas* c, double x0, double z0, double w, double h, Rng* rng) {
  const double frame = rng->Bernoulli(0.5) ? rng->Uniform(175.0, 240.0)
                                           : rng->Uniform(15.0, 60.0);
  const double th = rng->Uniform(0.05, 0.1);
  const double glass = rng->Uniform(20.0, 95.0);
  c->RectZ(x0, z0, x0 + w, z0 + h, glass);
  if (rng->Bernoulli(0.6)) {  // reflection: a lighter slanted band
    const double g = glass + rng->Uniform(20.0, 70.0);
    const double a = rng->Uniform(0.1, 0.6) * w;
    std::vector<cv::Point> p = {c->PtZ(x0 + a, z0 + h),
                                c->PtZ(x0 + a + 0.3 * w, z0 + h),
                                c->PtZ(x0 + 0.2 * w, z0), c->PtZ(x0, z0)};
    cv::fillConvexPoly(c->mat(), p, cv::Scalar(Grey(g)));
  }
  if (rng->Bernoulli(0.3)) {  // curtain
    const double cz = rng->Uniform(0.3, 0.9) * h;
    c->RectZ(x0, z0 + h - cz, x0 + w, z0 + h, rng->Uniform(110.0, 210.0));
  }
  if (rng->Bernoulli(0.5))
    c->RectZ(x0 + 0.5 * w - th / 2, z0, x0 + 0.5 * w + th / 2, z0 + h, frame);
  if (rng->Bernoulli(0.4)) {
    const double zt = z0 + rng->Uniform(0.6, 0.75) * h;
    c->RectZ(x0, zt - th / 2, x0 + w, zt + th / 2, frame);
  }
  c->FrameZ(x0, z0, x0 + w, z0 + h, th, frame);
  c->RectZ(x0 - 0.05, z0 - 0.07, x0 + w + 0.05, z0, Grey(frame + 30.0));
}

constexpr int kFonts[] = {cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_DUPLEX,
                          cv::FONT_HERSHEY_TRIPLEX, cv::FONT_HERSHEY_COMPLEX};
int RandomFont(Rng* rng) { return kFonts[rng->Below(4)]; }

// ---------------------------------------------------------------------------
// Road strip shapes, in global texel coordinates (x = column, y = row).
struct StripShape {
  enum Kind { kFill, kLine, kCircle };
  Kind kind = kFill;
  bool over_noise = true;  // drawn after the smooth noise (before the grain)
  std::vector<cv::Point2d> pts;
  double radius = 0.0;
  double value = 0.0;
  int thickness = 1;
  double row_min = 0.0, row_max = 0.0;
};

void FinishShape(StripShape* s) {
  s->row_min = s->row_max = s->pts.front().y;
  for (const auto& p : s->pts) {
    s->row_min = std::min(s->row_min, p.y);
    s->row_max = std::max(s->row_max, p.y);
  }
  s->row_min -= s->radius + s->thickness;
  s->row_max += s->radius + s->thickness;
}

void DrawStripShape(const StripShape& s, int row0, cv::Mat* chunk) {
  constexpr int kShift = 3;
  constexpr double kScale = 1 << kShift;
  std::vector<cv::Point> p;
  p.reserve(s.pts.size());
  for (const auto& q : s.pts) {
    p.emplace_back(static_cast<int>(std::lround(q.x * kScale)),
                   static_cast<int>(std::lround((q.y - row0) * kScale)));
  }
  const cv::Scalar v(s.value);
  switch (s.kind) {
    case StripShape::kFill: {
      const cv::Point* pp = p.data();
      const int n = static_cast<int>(p.size());
      cv::fillPoly(*chunk, &pp, &n, 1, v, cv::LINE_8, kShift);
      break;
    }
    case StripShape::kLine:
      cv::polylines(*chunk, p, false, v, s.thickness, cv::LINE_8, kShift);
      break;
    case StripShape::kCircle:
      cv::circle(*chunk, p.front(),
                 static_cast<int>(std::lround(s.radius * kScale)), v,
                 cv::FILLED, cv::LINE_8, kShift);
      break;
  }
}

// Fills a rows x cols strip in chunks of 1024 rows: base(row, col), shapes
// under the noise, smooth noise octaves {cell_px, amplitude}, shapes over
// the noise, per-column grain. `shapes` must be sorted by row_min.
template <typename Base>
cv::Mat RenderStrip(int rows, int cols, const Base& base,
                    const std::vector<StripShape>* shapes,
                    const std::vector<std::pair<double, float>>& octaves,
                    const std::vector<float>& grain, Rng* rng) {
  std::vector<LatticeNoise> noise;
  for (const auto& o : octaves) noise.emplace_back(rows, cols, o.first, rng);
  cv::Mat strip(rows, cols, CV_8UC1);
  constexpr int kChunk = 1024;
  size_t first_shape = 0;
  for (int row0 = 0; row0 < rows; row0 += kChunk) {
    const int h = std::min(kChunk, rows - row0);
    cv::Mat f(h, cols, CV_32FC1);
    for (int r = 0; r < h; ++r) {
      float* out = f.ptr<float>(r);
      for (int c = 0; c < cols; ++c) {
        out[c] = static_cast<float>(base(row0 + r, c));
      }
    }
    // Shapes are sorted by row_min: skip those finished above this chunk.
    while (first_shape < shapes->size() &&
           (*shapes)[first_shape].row_max < row0) {
      ++first_shape;
    }
    auto draw_layer = [&](bool over) {
      for (size_t i = first_shape; i < shapes->size(); ++i) {
        const StripShape& s = (*shapes)[i];
        if (s.row_min > row0 + h) break;
        if (s.row_max < row0 || s.over_noise != over) continue;
        DrawStripShape(s, row0, &f);
      }
    };
    draw_layer(false);
    for (size_t i = 0; i < noise.size(); ++i) {
      noise[i].AddTo(&f, row0, octaves[i].second);
    }
    draw_layer(true);
    for (int r = 0; r < h; ++r) {
      float* out = f.ptr<float>(r);
      int c = 0;
      while (c < cols) {
        uint64_t bits = rng->NextU64();
        for (int i = 0; i < 4 && c < cols; ++i, ++c, bits >>= 16) {
          out[c] +=
              grain[c] * (static_cast<float>(bits & 0xFFFF) / 32767.5f - 1.0f);
        }
      }
    }
    cv::Mat dst = strip.rowRange(row0, row0 + h);
    f.convertTo(dst, CV_8UC1);
  }
  return strip;
}

}  // namespace

LatticeNoise::LatticeNoise(int rows, int cols, double cell_px, Rng* rng)
    : cell_px_(std::max(1.0, cell_px)) {
  const int lr = static_cast<int>(rows / cell_px_) + 3;
  const int lc = static_cast<int>(cols / cell_px_) + 3;
  lattice_.create(lr, lc, CV_32FC1);
  for (int r = 0; r < lr; ++r) {
    float* row = lattice_.ptr<float>(r);
    for (int c = 0; c < lc; ++c) {
      row[c] = static_cast<float>(rng->Uniform(-1.0, 1.0));
    }
  }
}

void LatticeNoise::AddTo(cv::Mat* dst, int row_offset, float amplitude) const {
  const int cols = dst->cols;
  std::vector<int> ix(cols);
  std::vector<float> wx(cols);
  for (int c = 0; c < cols; ++c) {
    const double f = (c + 0.5) / cell_px_;
    const int i = static_cast<int>(f);
    ix[c] = std::min(i, lattice_.cols - 2);
    wx[c] = Smooth(f - i);
  }
  for (int r = 0; r < dst->rows; ++r) {
    const double f = (r + row_offset + 0.5) / cell_px_;
    const int i = std::min(static_cast<int>(f), lattice_.rows - 2);
    const float wy = Smooth(std::min(1.0, f - i));
    const float* l0 = lattice_.ptr<float>(i);
    const float* l1 = lattice_.ptr<float>(i + 1);
    float* out = dst->ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      const int j = ix[c];
      const float a = l0[j] + wx[c] * (l0[j + 1] - l0[j]);
      const float b = l1[j] + wx[c] * (l1[j + 1] - l1[j]);
      out[c] += amplitude * (a + wy * (b - a));
    }
  }
}

void AddGrain(cv::Mat* dst, float amplitude, Rng* rng) {
  const float k = 2.0f * amplitude / 65535.0f;
  for (int r = 0; r < dst->rows; ++r) {
    float* out = dst->ptr<float>(r);
    int c = 0;
    while (c < dst->cols) {
      uint64_t bits = rng->NextU64();
      for (int i = 0; i < 4 && c < dst->cols; ++i, ++c, bits >>= 16) {
        out[c] += k * static_cast<float>(bits & 0xFFFF) - amplitude;
      }
    }
  }
}

std::string RandomWord(Rng* rng, int min_len, int max_len) {
  static const char kChars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  const int n = min_len + static_cast<int>(rng->Below(
                              static_cast<uint64_t>(max_len - min_len + 1)));
  std::string s;
  for (int i = 0; i < n; ++i) s += kChars[rng->Below(36)];
  return s;
}

// ---------------------------------------------------------------------------
cv::Mat MakeRoadStrip(const RoadLayout& layout, double length_m, double texel_m,
                      Rng* rng) {
  const double t = texel_m;
  const int rows = std::max(1, static_cast<int>(std::ceil(length_m / t)));
  const double y_left = layout.YLeft();
  const int cols =
      std::max(1, static_cast<int>(std::ceil((y_left - layout.YRight()) / t)));
  auto col = [&](double y) { return (y_left - y) / t; };
  const double lw = layout.lane_width_m, pw = layout.parking_width_m;
  // Band edges (columns), left to right.
  const double c_lpark = col(1.5 * lw + pw);   // left pavement | parking
  const double c_llane = col(1.5 * lw);        // left parking | lane
  const double c_centre = col(0.5 * lw);       // centre line
  const double c_rlane = col(-0.5 * lw);       // right lane | parking
  const double c_rpark = col(-0.5 * lw - pw);  // right parking | pavement
  const uint64_t cell_seed = rng->NextU64();

  // Per column: band (0 pavement, 1 parking, 2 lane) and grain amplitude.
  std::vector<int> band(cols);
  std::vector<float> grain(cols);
  for (int c = 0; c < cols; ++c) {
    const double x = c + 0.5;
    if (x < c_lpark || x >= c_rpark) {
      band[c] = 0;
      grain[c] = 6.0f;
    } else if (x < c_llane || x >= c_rlane) {
      band[c] = 1;
      grain[c] = 7.0f;
    } else {
      band[c] = 2;
      grain[c] = 13.0f;
    }
  }

  // Shapes along the strip.
  std::vector<StripShape> shapes;
  auto rect = [&](double c0, double r0, double c1, double r1, double v,
                  bool over) {
    StripShape s;
    s.kind = StripShape::kFill;
    s.over_noise = over;
    s.pts = {{c0, r0}, {c1, r0}, {c1, r1}, {c0, r1}};
    s.value = v;
    FinishShape(&s);
    shapes.push_back(s);
  };
  const double line_w = 0.1 / t;
  const double len_rows = rows;
  // Solid edge lines and the dashed centre line (3 m dash, 9 m gap).
  for (double c : {c_llane, c_rlane}) {
    for (double r = 0.0; r < len_rows; r += 400.0) {
      rect(c - line_w / 2, r, c + line_w / 2, std::min(len_rows, r + 400.0),
           rng->Uniform(200.0, 225.0), true);
    }
  }
  for (double s = rng->Uniform(0.0, 12.0); s < length_m; s += 12.0) {
    rect(c_centre - line_w / 2, s / t, c_centre + line_w / 2, (s + 3.0) / t,
         rng->Uniform(195.0, 225.0), true);
  }
  // Parking bay lines.
  for (double s = rng->Uniform(0.0, 5.5); s < length_m; s += 5.5) {
    rect(c_lpark, s / t, c_llane, s / t + 0.08 / t, 200.0, true);
    rect(c_rlane, s / t, c_rpark, s / t + 0.08 / t, 200.0, true);
  }
  // Kerbs.
  for (double c : {c_lpark, c_rpark}) {
    for (double r = 0.0; r < len_rows; r += 400.0) {
      rect(c - 0.08 / t, r, c + 0.08 / t, std::min(len_rows, r + 400.0), 178.0,
           true);
    }
  }
  // Zebra crossings with a stop line before them.
  for (double s = rng->Uniform(40.0, 150.0); s + 5.0 < length_m;
       s += rng->Uniform(100.0, 220.0)) {
    const double stripe = 0.5 / t;
    for (double c = c_llane + 0.25 / t; c + stripe <= c_rlane;
         c += 2 * stripe) {
      rect(c, s / t, c + stripe, (s + 4.0) / t, rng->Uniform(205.0, 230.0),
           true);
    }
    rect(c_centre, (s - 2.3) / t, c_rlane, (s - 2.0) / t, 215.0, true);
  }
  // Arrows in either lane.
  for (double s = rng->Uniform(10.0, 60.0); s + 5.0 < length_m;
       s += rng->Uniform(35.0, 90.0)) {
    const bool own = rng->Bernoulli(0.6);
    const double cm = own ? (c_centre + c_rlane) / 2 : (c_llane + c_centre) / 2;
    const double dir = own ? 1.0 : -1.0;
    const double r0 = s / t, shaft = 3.0 / t, head = 1.2 / t;
    const double hw = 0.08 / t, hh = 0.35 / t;
    StripShape a;
    a.kind = StripShape::kFill;
    a.value = rng->Uniform(200.0, 225.0);
    a.pts = {{cm - hw, r0},
             {cm + hw, r0},
             {cm + hw, r0 + dir * shaft},
             {cm + hh, r0 + dir * shaft},
             {cm, r0 + dir * (shaft + head)},
             {cm - hh, r0 + dir * shaft},
             {cm - hw, r0 + dir * shaft}};
    FinishShape(&a);
    shapes.push_back(a);
  }
  // Patches and oil stains (under the noise), manholes and cracks (over).
  for (double s = rng->Uniform(0.0, 8.0); s < length_m;
       s += rng->Uniform(4.0, 16.0)) {
    const double c0 = rng->Uniform(c_llane, c_rlane - 0.5 / t);
    const double w = rng->Uniform(0.4, 3.0) / t, l = rng->Uniform(0.4, 3.0) / t;
    if (rng->Bernoulli(0.5)) {
      rect(c0, s / t, std::min(c0 + w, c_rlane), s / t + l,
           rng->Uniform(72.0, 118.0), false);
    } else {
      StripShape e;
      e.kind = StripShape::kCircle;
      e.over_noise = false;
      e.pts = {{c0, s / t}};
      e.radius = rng->Uniform(0.15, 0.6) / t;
      e.value = rng->Uniform(55.0, 80.0);
      FinishShape(&e);
      shapes.push_back(e);
    }
  }
  for (double s = rng->Uniform(5.0, 30.0); s < length_m;
       s += rng->Uniform(15.0, 45.0)) {
    const double cx = rng->Uniform(c_llane + 0.5 / t, c_rlane - 0.5 / t);
    const double cy = s / t, rad = 0.3 / t;
    StripShape m;
    m.kind = StripShape::kCircle;
    m.pts = {{cx, cy}};
    m.radius = rad + 0.05 / t;
    m.value = 150.0;
    FinishShape(&m);
    shapes.push_back(m);
    m.radius = rad;
    m.value = rng->Uniform(50.0, 80.0);
    shapes.push_back(m);
    for (double d = -rad * 0.7; d <= rad * 0.7; d += rad * 0.35) {
      StripShape g;
      g.kind = StripShape::kLine;
      g.pts = {{cx - rad * 0.7, cy + d}, {cx + rad * 0.7, cy + d}};
      g.value = 120.0;
      FinishShape(&g);
      shapes.push_back(g);
    }
  }
  for (double s = rng->Uniform(0.0, 6.0); s < length_m;
       s += rng->Uniform(2.0, 10.0)) {
    StripShape k;
    k.kind = StripShape::kLine;
    k.value = rng->Uniform(40.0, 65.0);
    k.thickness = 1;
    double x = rng->Uniform(0.0, static_cast<double>(cols)), y = s / t;
    double heading = rng->Uniform(0.0, 2.0 * kPi);
    const int n = 4 + static_cast<int>(rng->Below(10));
    for (int i = 0; i < n; ++i) {
      k.pts.emplace_back(x, y);
      heading += rng->Uniform(-0.8, 0.8);
      const double step = rng->Uniform(0.1, 0.4) / t;
      x += step * std::cos(heading);
      y += step * std::sin(heading);
    }
    FinishShape(&k);
    shapes.push_back(k);
  }
  std::sort(shapes.begin(), shapes.end(),
            [](const StripShape& a, const StripShape& b) {
              return a.row_min < b.row_min;
            });

  const int tile = std::max(2, static_cast<int>(std::lround(0.3 / t)));
  const int brick_l = std::max(2, static_cast<int>(std::lround(0.2 / t)));
  const int brick_w = std::max(2, static_cast<int>(std::lround(0.1 / t)));
  auto base = [&](int gr, int c) {
    if (band[c] == 2) return 92.0;
    if (band[c] == 1) {  // bricks, running bond along the path
      const int bc = c / brick_w;
      const int off = (bc % 2) * (brick_l / 2);
      const int br = (gr + off) / brick_l;
      const bool joint = (c % brick_w == 0) || ((gr + off) % brick_l == 0);
      return joint ? 85.0
                   : 112.0 + 30.0 * (CellUniform(cell_seed, br, bc) - 0.5);
    }
    // Pavement slabs.
    const bool joint = (c % tile == 0) || (gr % tile == 0);
    return joint ? 115.0
                 : 150.0 +
                       24.0 * (CellUniform(cell_seed + 1, gr / tile, c / tile) -
                               0.5);
  };
  return RenderStrip(rows, cols, base, &shapes,
                     {{4.0 / t, 9.0f}, {1.0 / t, 6.0f}, {0.2 / t, 5.0f}}, grain,
                     rng);
}

cv::Mat MakeVergeStrip(double length_m, double width_m, double texel_m,
                       Rng* rng) {
  const double t = texel_m;
  const int rows = std::max(1, static_cast<int>(std::ceil(length_m / t)));
  const int cols = std::max(1, static_cast<int>(std::ceil(width_m / t)));
  const double base = rng->Uniform(95.0, 120.0);
  std::vector<StripShape> shapes;
  // Bushes and bare patches (soft, under the noise), stones and kerb-like
  // edging (over it).
  for (double s = rng->Uniform(0.0, 3.0); s < length_m;
       s += rng->Uniform(0.5, 3.0)) {
    StripShape e;
    e.kind = StripShape::kCircle;
    e.over_noise = rng->Bernoulli(0.3);
    e.pts = {{rng->Uniform(0.0, static_cast<double>(cols)), s / t}};
    e.radius = rng->Uniform(0.1, e.over_noise ? 0.25 : 1.2) / t;
    e.value = rng->Bernoulli(0.5) ? rng->Uniform(45.0, 85.0)
                                  : rng->Uniform(135.0, 175.0);
    FinishShape(&e);
    shapes.push_back(e);
  }
  std::sort(shapes.begin(), shapes.end(),
            [](const StripShape& a, const StripShape& b) {
              return a.row_min < b.row_min;
            });
  const std::vector<float> grain(cols, 10.0f);
  return RenderStrip(
      rows, cols, [base](int, int) { return base; }, &shapes,
      {{5.0 / t, 18.0f}, {1.0 / t, 12.0f}, {0.25 / t, 8.0f}}, grain, rng);
}

// ---------------------------------------------------------------------------
cv::Mat MakeFacadeTexture(int width_px, int height_px, double texel_m,
                          Rng* rng) {
  const double base = rng->Uniform(70.0, 190.0);
  Canvas c(width_px, height_px, texel_m, base);
  const double w = c.width_m(), h = c.height_m();
  const double material = rng->Uniform();
  if (material < 0.35) {  // brick with per-brick shades
    const double bl = 0.3, bh = 0.12;
    const double mortar = Grey(base + (rng->Bernoulli(0.5) ? 35.0 : -35.0));
    const int courses = static_cast<int>(h / bh) + 1;
    for (int k = 0; k < courses; ++k) {
      const double z0 = k * bh;
      const double off = (k % 2) * bl / 2;
      for (double x = -off; x < w; x += bl) {
        c.RectZ(x, z0, x + bl, z0 + bh, base + rng->Uniform(-18.0, 18.0));
      }
      c.RectZ(0.0, z0, w, z0 + texel_m, mortar);
    }
  } else if (material < 0.65) {  // plaster panels with seams
    const double pw = rng->Uniform(1.2, 3.0), ph = rng->Uniform(0.8, 2.0);
    for (double x = 0.0; x < w; x += pw) {
      for (double z = 0.0; z < h; z += ph) {
        c.RectZ(x, z, x + pw, z + ph, base + rng->Uniform(-10.0, 10.0));
      }
      c.RectZ(x, 0.0, x + 0.03, h, base - 40.0);
    }
  }
  c.Noise(2.0, 14.0f, rng);
  c.Noise(0.5, 9.0f, rng);
  c.Noise(0.12, 6.0f, rng);

  // Storeys of windows.
  const double ground_floor = rng->Uniform(3.5, 4.5);
  const double storey = rng->Uniform(2.8, 3.4);
  const double spacing = rng->Uniform(2.2, 3.6);
  const double win_w = rng->Uniform(0.8, std::min(1.6, spacing - 0.6));
  const double win_h = rng->Uniform(1.2, std::min(1.8, storey - 0.9));
  const double sill = rng->Uniform(0.7, 1.0);
  const int columns = std::max(1, static_cast<int>((w - 0.6) / spacing));
  const double x_start = (w - columns * spacing) / 2.0;
  const double cornice = Grey(base + (rng->Bernoulli(0.5) ? 45.0 : -45.0));
  for (double z = ground_floor; z + sill + win_h < h - 0.3; z += storey) {
    if (rng->Bernoulli(0.5)) c.RectZ(0.0, z - 0.08, w, z + 0.08, cornice);
    for (int k = 0; k < columns; ++k) {
      if (rng->Bernoulli(0.08)) continue;
      const double x0 = x_start + k * spacing + (spacing - win_w) / 2;
      DrawWindow(&c, x0, z + sill, win_w, win_h, rng);
    }
  }
  // Ground floor: shop windows, doors, sign boards.
  double x = rng->Uniform(0.2, 1.0);
  while (x < w - 1.0) {
    if (rng->Bernoulli(0.35)) {  // door
      const double dw = rng->Uniform(0.9, 1.3);
      if (x + dw > w - 0.2) break;
      const double dv = rng->Uniform(15.0, 90.0);
      c.RectZ(x, 0.0, x + dw, 2.2, dv);
      c.FrameZ(x, 0.0, x + dw, 2.2, 0.06, Grey(dv + 90.0));
      c.RectZ(x + dw - 0.2, 1.0, x + dw - 0.12, 1.15, 200.0);
      x += dw + rng->Uniform(0.3, 1.0);
    } else {  // shop window with goods and a sign board above
      const double sw = std::min(rng->Uniform(1.6, 4.0), w - 0.2 - x);
      if (sw < 0.8) break;
      const double top = std::min(ground_floor - 0.9, 2.9);
      const double glass = rng->Uniform(15.0, 60.0);
      c.RectZ(x, 0.4, x + sw, top, glass);
      const int goods = 2 + static_cast<int>(rng->Below(6));
      for (int i = 0; i < goods; ++i) {
        const double gx = x + rng->Uniform(0.1, sw - 0.3);
        const double gw = rng->Uniform(0.1, 0.5), gh = rng->Uniform(0.1, 0.8);
        const double gz = rng->Uniform(0.5, top - gh);
        c.RectZ(gx, gz, std::min(gx + gw, x + sw - 0.05), gz + gh,
                Contrasting(glass, 60.0, rng));
      }
      c.FrameZ(x, 0.4, x + sw, top, 0.07, rng->Uniform(0.0, 255.0));
      if (rng->Bernoulli(0.8) && top + 0.75 < ground_floor) {
        const double board = rng->Uniform(0.0, 255.0);
        c.RectZ(x, top + 0.1, x + sw, top + 0.7, board);
        c.TextZ(RandomWord(rng, 3, 9), x + 0.1, top + 0.22,
                rng->Uniform(0.3, 0.42), sw - 0.2,
                Contrasting(board, 90.0, rng), RandomFont(rng));
      }
      x += sw + rng->Uniform(0.2, 0.8);
    }
  }
  // Posters, drain pipe, stains and graffiti.
  const int posters = static_cast<int>(rng->Below(3));
  for (int i = 0; i < posters; ++i) {
    const double px = rng->Uniform(0.0, std::max(0.1, w - 0.8));
    const double pz = rng->Uniform(0.8, 1.6);
    const double pv = rng->Uniform(150.0, 250.0);
    c.RectZ(px, pz, px + 0.6, pz + 0.85, pv);
    c.TextZ(RandomWord(rng, 2, 5), px + 0.05, pz + 0.5, 0.15, 0.5, pv - 130.0,
            RandomFont(rng));
    c.CircleZ(px + 0.3, pz + 0.2, 0.12, pv - 90.0);
  }
  if (rng->Bernoulli(0.6)) {
    const double dx = rng->Uniform(0.2, std::max(0.3, w - 0.2));
    c.RectZ(dx, 0.0, dx + 0.1, h, rng->Uniform(30.0, 220.0));
  }
  AddBlobs(&c, 3 + static_cast<int>(rng->Below(8)), 3.0, 0.8, rng);
  for (int i = 0, n = static_cast<int>(rng->Below(3)); i < n; ++i) {
    std::vector<cv::Point> pts;
    double gx = rng->Uniform(0.0, w), gz = rng->Uniform(0.3, 2.0);
    for (int k = 0; k < 8; ++k) {
      pts.push_back(c.PtZ(gx, gz));
      gx += rng->Uniform(-0.3, 0.4);
      gz += rng->Uniform(-0.3, 0.3);
    }
    cv::polylines(c.mat(), pts, false, cv::Scalar(rng->Uniform(0.0, 255.0)),
                  std::max(1, c.Px(0.05)));
  }
  AddGrain(&c.mat(), 4.0f, rng);
  return c.ToGrey();
}

cv::Mat MakeSideWallTexture(int width_px, int height_px, double texel_m,
                            Rng* rng) {
  const double base = rng->Uniform(60.0, 180.0);
  Canvas c(width_px, height_px, texel_m, base);
  c.Noise(3.0, 16.0f, rng);
  c.Noise(0.6, 8.0f, rng);
  const double w = c.width_m(), h = c.height_m();
  const int n = static_cast<int>(rng->Below(5));
  for (int i = 0; i < n; ++i) {
    const double x = rng->Uniform(0.3, std::max(0.4, w - 1.2));
    const double z = rng->Uniform(1.0, std::max(1.1, h - 2.0));
    DrawWindow(&c, x, z, rng->Uniform(0.5, 0.9), rng->Uniform(0.6, 1.2), rng);
  }
  AddBlobs(&c, 2 + static_cast<int>(rng->Below(4)), h, 1.2, rng);
  AddGrain(&c.mat(), 4.0f, rng);
  return c.ToGrey();
}

// ---------------------------------------------------------------------------
cv::Mat MakeCarSideTexture(int width_px, int height_px, double texel_m,
                           double body, Rng* rng) {
  Canvas c(width_px, height_px, texel_m, body);
  const double l = c.width_m(), h = c.height_m();
  c.Noise(0.8, 6.0f, rng);
  const double glass = rng->Uniform(20.0, 70.0);
  // Cabin windows between pillars; bonnet and boot above the belt line are
  // the lighter sky seen past the car's shoulders.
  const double belt = 0.62 * h;
  c.RectZ(0.0, belt + 0.05, 0.22 * l, h, Grey(body + 25.0));
  c.RectZ(0.86 * l, belt + 0.05, l, h, Grey(body + 25.0));
  c.RectZ(0.25 * l, belt + 0.05, 0.84 * l, h - 0.08, glass);
  c.RectZ(0.53 * l, belt + 0.05, 0.56 * l, h - 0.08, Grey(body - 20.0));
  c.RectZ(0.0, belt - 0.02, l, belt + 0.05, Grey(body - 35.0));
  // Doors, handles, sill.
  for (double f : {0.3, 0.55, 0.8}) {
    c.RectZ(f * l, 0.25, f * l + texel_m, belt, Grey(body - 45.0));
  }
  c.RectZ(0.45 * l, belt - 0.15, 0.5 * l, belt - 0.1, Grey(body + 60.0));
  c.RectZ(0.7 * l, belt - 0.15, 0.75 * l, belt - 0.1, Grey(body + 60.0));
  c.RectZ(0.0, 0.0, l, 0.25, Grey(body - 50.0));
  // Wheels: tyre, rim, spokes, hub.
  for (double f : {0.18, 0.82}) {
    const double cx = f * l, cz = 0.32;
    c.CircleZ(cx, cz, 0.32, 25.0);
    const double rim = rng->Uniform(120.0, 200.0);
    c.CircleZ(cx, cz, 0.2, rim);
    const int spokes = 4 + static_cast<int>(rng->Below(4));
    const double a0 = rng->Uniform(0.0, kPi);
    for (int k = 0; k < spokes; ++k) {
      const double a = a0 + 2.0 * kPi * k / spokes;
      c.LineZ(cx, cz, cx + 0.18 * std::cos(a), cz + 0.18 * std::sin(a), 0.03,
              rim - 80.0);
    }
    c.CircleZ(cx, cz, 0.05, 60.0);
  }
  if (rng->Bernoulli(0.3)) {
    c.TextZ(RandomWord(rng, 3, 7), 0.3 * l, 0.35, 0.14, 0.4 * l,
            Contrasting(body, 80.0, rng), RandomFont(rng));
  }
  AddGrain(&c.mat(), 3.0f, rng);
  return c.ToGrey();
}

cv::Mat MakeCarEndTexture(int width_px, int height_px, double texel_m,
                          double body, bool rear, Rng* rng) {
  Canvas c(width_px, height_px, texel_m, body);
  const double w = c.width_m(), h = c.height_m();
  c.Noise(0.5, 5.0f, rng);
  const double belt = 0.62 * h;
  c.RectZ(0.12 * w, belt + 0.05, 0.88 * w, h - 0.08, rng->Uniform(20.0, 70.0));
  c.RectZ(0.0, 0.0, w, 0.3, Grey(body - 50.0));
  const double light =
      rear ? rng->Uniform(70.0, 130.0) : rng->Uniform(190.0, 240.0);
  c.RectZ(0.04 * w, belt - 0.25, 0.22 * w, belt - 0.05, light);
  c.RectZ(0.78 * w, belt - 0.25, 0.96 * w, belt - 0.05, light);
  c.RectZ(0.07 * w, belt - 0.2, 0.12 * w, belt - 0.1, 245.0);
  c.RectZ(0.88 * w, belt - 0.2, 0.93 * w, belt - 0.1, 245.0);
  if (!rear) {  // grille
    for (double z = 0.35; z < belt - 0.28; z += 0.05) {
      c.RectZ(0.3 * w, z, 0.7 * w, z + 0.02, 30.0);
    }
  }
  const double px = 0.5 * w - 0.26, pz = 0.32;
  c.RectZ(px, pz, px + 0.52, pz + 0.11, 215.0);
  c.TextZ(RandomWord(rng, 6, 6), px + 0.03, pz + 0.02, 0.08, 0.46, 20.0,
          cv::FONT_HERSHEY_SIMPLEX);
  AddGrain(&c.mat(), 3.0f, rng);
  return c.ToGrey();
}

cv::Mat MakeCarRoofTexture(int width_px, int height_px, double texel_m,
                           double body, Rng* rng) {
  Canvas c(width_px, height_px, texel_m, Grey(body + 15.0));
  c.Noise(0.6, 8.0f, rng);
  if (rng->Bernoulli(0.4)) {
    c.RectZ(0.3 * c.width_m(), 0.25 * c.height_m(), 0.6 * c.width_m(),
            0.75 * c.height_m(), 35.0);
  }
  AddGrain(&c.mat(), 3.0f, rng);
  return c.ToGrey();
}

// ---------------------------------------------------------------------------
cv::Mat MakeTruckRearTexture(int width_px, int height_px, double texel_m,
                             Rng* rng) {
  const double base = rng->Uniform(150.0, 215.0);
  Canvas c(width_px, height_px, texel_m, base);
  const double w = c.width_m(), h = c.height_m();
  c.Noise(1.0, 8.0f, rng);
  c.Noise(0.2, 5.0f, rng);
  const double dark = rng->Uniform(25.0, 60.0);
  // Door frame, split, hinges, lock bars with handles and cams.
  c.FrameZ(0.0, 0.0, w, h, 0.09, dark);
  c.RectZ(w / 2 - 0.015, 0.0, w / 2 + 0.015, h, dark);
  for (double z : {0.45, 1.2, 2.0, h - 0.4}) {
    c.RectZ(0.05, z, 0.3, z + 0.09, 70.0);
    c.RectZ(w - 0.3, z, w - 0.05, z + 0.09, 70.0);
  }
  for (double fx : {0.28, 0.42, 0.58, 0.72}) {
    const double x = fx * w;
    c.RectZ(x - 0.02, 0.3, x + 0.02, h - 0.12, 90.0);
    c.RectZ(x - 0.05, 0.3, x + 0.05, 0.42, 60.0);
    c.RectZ(x - 0.05, h - 0.25, x + 0.05, h - 0.13, 60.0);
    const double hz = rng->Uniform(1.0, 1.4);
    c.RectZ(x - 0.02, hz, x + 0.13, hz + 0.05, 40.0);
  }
  // Lettering and stickers.
  const double letter = Contrasting(base, 110.0, rng);
  c.TextZ(RandomWord(rng, 4, 7), 0.15, h - 0.75, 0.32, w - 0.3, letter,
          RandomFont(rng));
  c.TextZ(RandomWord(rng, 5, 9), 0.2, h - 1.2, 0.16, w - 0.4, letter,
          RandomFont(rng));
  const double sx = rng->Uniform(0.3, w / 2 - 0.3);
  c.CircleZ(sx, 1.55, 0.16, 235.0);
  c.CircleZ(sx, 1.55, 0.16 - 0.035, 40.0);
  c.CircleZ(sx, 1.55, 0.16 - 0.06, 235.0);
  c.TextZ(std::to_string(40 + 10 * rng->Below(5)), sx - 0.08, 1.5, 0.09, 0.16,
          20.0, cv::FONT_HERSHEY_SIMPLEX);
  {  // warning triangle sticker
    const double tx = rng->Uniform(w / 2 + 0.2, w - 0.5), tz = 1.4;
    std::vector<cv::Point> tri = {c.PtZ(tx, tz), c.PtZ(tx + 0.3, tz),
                                  c.PtZ(tx + 0.15, tz + 0.26)};
    cv::fillConvexPoly(c.mat(), tri, cv::Scalar(30.0));
    std::vector<cv::Point> inner = {c.PtZ(tx + 0.05, tz + 0.03),
                                    c.PtZ(tx + 0.25, tz + 0.03),
                                    c.PtZ(tx + 0.15, tz + 0.2)};
    cv::fillConvexPoly(c.mat(), inner, cv::Scalar(230.0));
  }
  // Warning stripes, tail lights and number plate along the bottom.
  for (double x = -0.2; x < w; x += 0.2) {
    std::vector<cv::Point> p = {c.PtZ(x, 0.0), c.PtZ(x + 0.1, 0.0),
                                c.PtZ(x + 0.25, 0.18), c.PtZ(x + 0.15, 0.18)};
    cv::fillConvexPoly(c.mat(), p, cv::Scalar(230.0));
  }
  c.RectZ(0.0, 0.18, w, 0.2, 20.0);
  for (double x0 : {0.1, w - 0.5}) {
    c.RectZ(x0, 0.25, x0 + 0.4, 0.42, 35.0);
    c.RectZ(x0 + 0.03, 0.28, x0 + 0.13, 0.39, 240.0);
    c.RectZ(x0 + 0.15, 0.28, x0 + 0.25, 0.39, 120.0);
    c.RectZ(x0 + 0.27, 0.28, x0 + 0.37, 0.39, 190.0);
  }
  const double px = w / 2 - 0.26;
  c.RectZ(px, 0.25, px + 0.52, 0.36, 215.0);
  c.TextZ(RandomWord(rng, 6, 6), px + 0.03, 0.27, 0.08, 0.46, 20.0,
          cv::FONT_HERSHEY_SIMPLEX);
  AddBlobs(&c, 6, 1.0, 0.35, rng);
  AddGrain(&c.mat(), 4.0f, rng);
  return c.ToGrey();
}

cv::Mat MakeTruckSideTexture(int width_px, int height_px, double texel_m,
                             Rng* rng) {
  const double base = rng->Uniform(140.0, 220.0);
  Canvas c(width_px, height_px, texel_m, base);
  const double w = c.width_m(), h = c.height_m();
  c.Noise(1.5, 10.0f, rng);
  const double band = Contrasting(base, 80.0, rng);
  c.RectZ(0.0, 0.25, w, 0.6, band);
  c.TextZ(RandomWord(rng, 4, 8), 0.3, h * 0.45, 0.7, w - 0.6,
          Contrasting(base, 100.0, rng), RandomFont(rng));
  c.TextZ(RandomWord(rng, 6, 12), 0.4, h * 0.25, 0.25, w - 0.8,
          Contrasting(base, 90.0, rng), RandomFont(rng));
  for (int i = 0; i < 5; ++i) {
    c.CircleZ(rng->Uniform(0.0, w), rng->Uniform(0.8, h - 0.3),
              rng->Uniform(0.1, 0.4), rng->Uniform(0.0, 255.0));
  }
  c.FrameZ(0.0, 0.0, w, h, 0.06, 40.0);
  AddBlobs(&c, 5, 1.2, 0.4, rng);
  AddGrain(&c.mat(), 4.0f, rng);
  return c.ToGrey();
}

// ---------------------------------------------------------------------------
cv::Mat MakePoleTexture(int width_px, int height_px, Rng* rng) {
  cv::Mat f(height_px, width_px, CV_32FC1);
  const double base = rng->Uniform(70.0, 160.0);
  for (int c = 0; c < width_px; ++c) {
    const double shade = base + 50.0 * std::sin(kPi * (c + 0.5) / width_px);
    f.col(c).setTo(cv::Scalar(shade));
  }
  const int bands = static_cast<int>(rng->Below(4));
  for (int i = 0; i < bands; ++i) {
    const int r0 =
        static_cast<int>(rng->Below(static_cast<uint64_t>(height_px)));
    const int bh =
        2 +
        static_cast<int>(rng->Below(static_cast<uint64_t>(height_px / 20 + 1)));
    cv::rectangle(f, cv::Rect(0, r0, width_px, bh),
                  cv::Scalar(rng->Uniform(0.0, 255.0)), cv::FILLED);
  }
  AddGrain(&f, 5.0f, rng);
  cv::Mat out;
  f.convertTo(out, CV_8UC1);
  return out;
}

cv::Mat MakeSignTexture(int size_px, Rng* rng) {
  const double t = 1.0 / size_px;  // canvas in "sign widths"
  Canvas c(size_px, size_px, t, 60.0);
  const int kind = static_cast<int>(rng->Below(3));
  if (kind == 0) {  // prohibition: white disc, dark ring, number
    c.RectZ(0.0, 0.0, 1.0, 1.0, 215.0);
    c.CircleZ(0.5, 0.5, 0.47, 45.0);
    c.CircleZ(0.5, 0.5, 0.36, 235.0);
    c.TextZ(std::to_string(30 + 10 * rng->Below(6)), 0.27, 0.38, 0.26, 0.46,
            25.0, cv::FONT_HERSHEY_SIMPLEX);
  } else if (kind == 1) {  // information: dark square, white letter
    c.RectZ(0.0, 0.0, 1.0, 1.0, rng->Uniform(30.0, 80.0));
    c.FrameZ(0.04, 0.04, 0.96, 0.96, 0.05, 230.0);
    c.TextZ(RandomWord(rng, 1, 1), 0.28, 0.25, 0.5, 0.5, 235.0,
            cv::FONT_HERSHEY_DUPLEX);
  } else {  // warning: triangle
    c.RectZ(0.0, 0.0, 1.0, 1.0, 200.0);
    std::vector<cv::Point> tri = {c.PtZ(0.05, 0.1), c.PtZ(0.95, 0.1),
                                  c.PtZ(0.5, 0.92)};
    cv::fillConvexPoly(c.mat(), tri, cv::Scalar(40.0));
    std::vector<cv::Point> inner = {c.PtZ(0.2, 0.2), c.PtZ(0.8, 0.2),
                                    c.PtZ(0.5, 0.72)};
    cv::fillConvexPoly(c.mat(), inner, cv::Scalar(235.0));
    c.RectZ(0.47, 0.3, 0.53, 0.55, 30.0);
  }
  AddGrain(&c.mat(), 4.0f, rng);
  return c.ToGrey();
}

}  // namespace pgloc
