// Procedural grey-level textures for the stereo renderer: multi-scale value
// noise, rectangles, blobs, text and line work, drawn from a seeded Rng so a
// scene is identical for a seed. Each texture is distinct (random layout,
// shades and words), which gives a feature tracker unique, non-repetitive
// corners and blobs.
//
// Texture axes: column = along the texture's u axis, row = along v (rows go
// down, as in an image); every maker takes the texel size in metres so that
// windows, wheels or lane markings get their real sizes.
#ifndef PGLOC_SIM_RENDER_TEXTURES_H_
#define PGLOC_SIM_RENDER_TEXTURES_H_

#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sim/random.h"

namespace pgloc {

// Smooth value noise: uniform values in [-1, 1] on a lattice every `cell_px`
// texels, interpolated with smoothstep weights. One lattice covers a virtual
// image of rows x cols texels, so a long strip can be filled in chunks that
// join seamlessly.
class LatticeNoise {
 public:
  LatticeNoise(int rows, int cols, double cell_px, Rng* rng);
  // dst: CV_32FC1, rows [row_offset, row_offset + dst->rows) of the virtual
  // image (columns from 0). Adds amplitude * noise.
  void AddTo(cv::Mat* dst, int row_offset, float amplitude) const;

 private:
  double cell_px_;
  cv::Mat lattice_;  // CV_32FC1
};

// Adds independent uniform noise in [-amplitude, amplitude] per texel
// (CV_32FC1).
void AddGrain(cv::Mat* dst, float amplitude, Rng* rng);

// A random upper-case word of `min_len`..`max_len` letters and digits.
std::string RandomWord(Rng* rng, int min_len, int max_len);

// The road's cross-section, lateral offsets y (m, left positive) from the
// path the vehicle drives (the middle of the right-hand lane).
struct RoadLayout {
  double lane_width_m = 3.5;      // m
  double parking_width_m = 2.3;   // m, parking strip beside each lane
  double sidewalk_width_m = 2.5;  // m

  double YLeft() const {  // m, outer edge of the left pavement
    return 1.5 * lane_width_m + parking_width_m + sidewalk_width_m;
  }
  double YRight() const {  // m, outer edge of the right pavement
    return -(0.5 * lane_width_m + parking_width_m + sidewalk_width_m);
  }
};

// Road strip: rows along the path (row r at arc length r * texel_m from the
// strip's start), columns across it (column c at lateral offset
// layout.YLeft() - c * texel_m, i.e. left to right when looking forward):
// asphalt lanes with edge lines, a dashed centre line, zebra crossings,
// arrows, manholes, patches and cracks, brick-paved parking strips with bay
// lines, kerbs and paved sidewalks.
cv::Mat MakeRoadStrip(const RoadLayout& layout, double length_m, double texel_m,
                      Rng* rng);

// Ground beyond a sidewalk (front gardens, gravel, verges): rows along the
// path, columns away from the road, with bushes, patches and stones.
cv::Mat MakeVergeStrip(double length_m, double width_m, double texel_m,
                       Rng* rng);

// Building front of width x height texels, texel_m metres each: storeys of
// windows (frames, glass, curtains, mullions), shop fronts with doors, sign
// boards with text, brick, plaster or concrete, stains and graffiti.
cv::Mat MakeFacadeTexture(int width_px, int height_px, double texel_m,
                          Rng* rng);
// A building's side wall: plainer, a few small windows.
cv::Mat MakeSideWallTexture(int width_px, int height_px, double texel_m,
                            Rng* rng);

// Parked car faces (body grey level `body`): side with wheels, windows and
// doors (front to the left of the texture); rear or front end with lights,
// window and number plate; roof.
cv::Mat MakeCarSideTexture(int width_px, int height_px, double texel_m,
                           double body, Rng* rng);
cv::Mat MakeCarEndTexture(int width_px, int height_px, double texel_m,
                          double body, bool rear, Rng* rng);
cv::Mat MakeCarRoofTexture(int width_px, int height_px, double texel_m,
                           double body, Rng* rng);

// Lorry box: rear doors (hinges, lock bars, lights, plate, warning stripes,
// lettering) and sides (advertising).
cv::Mat MakeTruckRearTexture(int width_px, int height_px, double texel_m,
                             Rng* rng);
cv::Mat MakeTruckSideTexture(int width_px, int height_px, double texel_m,
                             Rng* rng);

// Street furniture: a metal pole and a square traffic sign plate.
cv::Mat MakePoleTexture(int width_px, int height_px, Rng* rng);
cv::Mat MakeSignTexture(int size_px, Rng* rng);

}  // namespace pgloc

#endif  // PGLOC_SIM_RENDER_TEXTURES_H_
