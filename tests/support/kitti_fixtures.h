// Calibration files of a KITTI raw drive, 2011_09_26 (7 significant digits
// as KITTI writes them), for the tests that write a KITTI drive.
#ifndef PGLOC_TESTS_SUPPORT_KITTI_FIXTURES_H_
#define PGLOC_TESTS_SUPPORT_KITTI_FIXTURES_H_

namespace pgloc {
namespace kitti_fixtures {

inline constexpr char kCamToCam[] =
    "calib_time: 09-Jan-2012 13:57:47\n"
    "corner_dist: 9.950000e-02\n"
    "S_00: 1.392000e+03 5.120000e+02\n"
    "S_rect_00: 1.242000e+03 3.750000e+02\n"
    "R_rect_00: 9.999239e-01 9.837760e-03 -7.445048e-03 -9.869795e-03 "
    "9.999421e-01 -4.278459e-03 7.402527e-03 4.351614e-03 9.999631e-01\n"
    "P_rect_00: 7.215377e+02 0.000000e+00 6.095593e+02 0.000000e+00 "
    "0.000000e+00 7.215377e+02 1.728540e+02 0.000000e+00 0.000000e+00 "
    "0.000000e+00 1.000000e+00 0.000000e+00\n"
    "P_rect_01: 7.215377e+02 0.000000e+00 6.095593e+02 -3.875744e+02 "
    "0.000000e+00 7.215377e+02 1.728540e+02 0.000000e+00 0.000000e+00 "
    "0.000000e+00 1.000000e+00 0.000000e+00\n";
inline constexpr char kVeloToCam[] =
    "calib_time: 15-Mar-2012 11:37:16\n"
    "R: 7.533745e-03 -9.999714e-01 -6.166020e-04 1.480249e-02 7.280733e-04 "
    "-9.998902e-01 9.998621e-01 7.523790e-03 1.480755e-02\n"
    "T: -4.069766e-03 -7.631618e-02 -2.717806e-01\n"
    "delta_f: 0.000000e+00 0.000000e+00\n"
    "delta_c: 0.000000e+00 0.000000e+00\n";
inline constexpr char kImuToVelo[] =
    "calib_time: 25-May-2012 16:47:16\n"
    "R: 9.999976e-01 7.553071e-04 -2.035826e-03 -7.854027e-04 9.998898e-01 "
    "-1.482298e-02 2.024406e-03 1.482454e-02 9.998881e-01\n"
    "T: -8.086759e-01 3.195559e-01 -7.997231e-01\n";

}  // namespace kitti_fixtures
}  // namespace pgloc

#endif  // PGLOC_TESTS_SUPPORT_KITTI_FIXTURES_H_
