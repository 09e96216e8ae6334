// One stereo rig in every calibration form pgloc reads: the EuRoC MH_01
// pair (cam0 left, cam1 right) as EuRoC's sensor.yaml files, as Kalibr's
// camchain.yaml and as an OpenCV FileStorage file of cv::stereoCalibrate's
// results. Hand-written from EuRoC's published values (T_cn_cnm1 = R|T =
// inverse(T_BS cam1) * T_BS cam0, 17 digits); shared by the io, vo and
// pipeline tests.
#ifndef PGLOC_TESTS_IO_CALIB_FIXTURES_H_
#define PGLOC_TESTS_IO_CALIB_FIXTURES_H_

namespace pgloc {
namespace calib_fixtures {

// EuRoC's sensor.yaml of cam0 and cam1 (MH_01), as shipped.
inline constexpr char kEurocCam0[] =
    "%YAML:1.0\n"
    "sensor_type: camera\n"
    "T_BS:\n"
    "  cols: 4\n"
    "  rows: 4\n"
    "  data: [0.0148655429818, -0.999880929698, 0.00414029679422, "
    "-0.0216401454975,\n"
    "         0.999557249008, 0.0149672133247, 0.025715529948, "
    "-0.064676986768,\n"
    "        -0.0257744366974, 0.00375618835797, 0.999660727178, "
    "0.00981073058949,\n"
    "         0.0, 0.0, 0.0, 1.0]\n"
    "resolution: [752, 480]\n"
    "camera_model: pinhole\n"
    "intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv\n"
    "distortion_model: radial-tangential\n"
    "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, "
    "1.76187114e-05]\n";
inline constexpr char kEurocCam1[] =
    "%YAML:1.0\n"
    "sensor_type: camera\n"
    "T_BS:\n"
    "  cols: 4\n"
    "  rows: 4\n"
    "  data: [0.0125552670891, -0.999755099723, 0.0182237714554, "
    "-0.0198435579556,\n"
    "         0.999598781151, 0.0130119051815, 0.0251588363115, "
    "0.0453689425024,\n"
    "        -0.0253898008918, 0.0179005838253, 0.999517347078, "
    "0.00786212447038,\n"
    "         0.0, 0.0, 0.0, 1.0]\n"
    "resolution: [752, 480]\n"
    "camera_model: pinhole\n"
    "intrinsics: [457.587, 456.134, 379.999, 255.238] #fu, fv, cu, cv\n"
    "distortion_model: radial-tangential\n"
    "distortion_coefficients: [-0.28368365,  0.07451284, -0.00010473, "
    "-3.55590700e-05]\n";

// The same rig as Kalibr writes it (kalibr_calibrate_cameras); T_cn_cnm1 =
// inverse(T_BS cam1) * T_BS cam0. Line numbers matter to the tests below.
inline constexpr char kCamchain[] =
    "cam0:\n"                                                       // 1
    "  cam_overlaps: [1]\n"                                         // 2
    "  camera_model: pinhole\n"                                     // 3
    "  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359,\n"  // 4
    "    1.76187114e-05]\n"                                         // 5
    "  distortion_model: radtan\n"                                  // 6
    "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"          // 7
    "  resolution: [752, 480]\n"                                    // 8
    "  rostopic: /cam0/image_raw\n"                                 // 9
    "cam1:\n"                                                       // 10
    "  T_cn_cnm1:\n"                                                // 11
    "  - [0.99999725647783888, 0.0023120671924280272, "
    "0.00037600810236756294, -0.11007380812716307]\n"  // 12
    "  - [-0.0023171357232781814, 0.99989804850687336, "
    "0.014089835846669719, 0.00039912154701429725]\n"  // 13
    "  - [-0.00034339312057230604, -0.014090668452699103, "
    "0.999900662637905, -0.00085370250335468651]\n"  // 14
    "  - [0.0, 0.0, 0.0, 1.0]\n"                     // 15
    "  cam_overlaps: [0]\n"                          // 16
    "  camera_model: pinhole\n"                      // 17
    "  distortion_coeffs: [-0.28368365, 0.07451284, -0.00010473, "
    "-3.55590700e-05]\n"                                    // 18
    "  distortion_model: radtan\n"                          // 19
    "  intrinsics: [457.587, 456.134, 379.999, 255.238]\n"  // 20
    "  resolution: [752, 480]\n"                            // 21
    "  rostopic: /cam1/image_raw\n";                        // 22

// The same rig as cv::FileStorage writes cv::stereoCalibrate's results
// (fs << "K1" << K1 << "D1" << D1 ... << "imageSize" << size).
inline constexpr char kOpenCv[] =
    "%YAML:1.0\n"            // 1
    "---\n"                  // 2
    "K1: !!opencv-matrix\n"  // 3
    "   rows: 3\n"           // 4
    "   cols: 3\n"           // 5
    "   dt: d\n"             // 6
    "   data: [ 4.5865399999999999e+02, 0., 3.6721499999999998e+02, 0.,\n"
    "       4.5729599999999999e+02, 2.4837500000000000e+02, 0., 0., 1. ]\n"
    "D1: !!opencv-matrix\n"  // 9
    "   rows: 1\n"           // 10
    "   cols: 4\n"           // 11
    "   dt: d\n"             // 12
    "   data: [ -2.8340811000000002e-01, 7.3959069999999999e-02,\n"
    "       1.9358999999999999e-04, 1.7618711399999999e-05 ]\n"  // 14
    "K2: !!opencv-matrix\n"                                      // 15
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 4.5758699999999999e+02, 0., 3.7999900000000002e+02, 0.,\n"
    "       4.5613400000000001e+02, 2.5523800000000000e+02, 0., 0., 1. ]\n"
    "D2: !!opencv-matrix\n"  // 21
    "   rows: 1\n"
    "   cols: 4\n"
    "   dt: d\n"
    "   data: [ -2.8368364999999998e-01, 7.4512840000000005e-02,\n"
    "       -1.0473000000000000e-04, -3.5559070000000001e-05 ]\n"  // 26
    "R: !!opencv-matrix\n"                                         // 27
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 9.9999725647783888e-01, 2.3120671924280272e-03,\n"
    "       3.7600810236756294e-04, -2.3171357232781814e-03,\n"
    "       9.9989804850687336e-01, 1.4089835846669719e-02,\n"
    "       -3.4339312057230604e-04, -1.4090668452699103e-02,\n"
    "       9.9990066263790500e-01 ]\n"  // 35
    "T: !!opencv-matrix\n"               // 36
    "   rows: 3\n"
    "   cols: 1\n"
    "   dt: d\n"
    "   data: [ -1.1007380812716307e-01, 3.9912154701429725e-04,\n"
    "       -8.5370250335468651e-04 ]\n"  // 41
    "imageSize: [ 752, 480 ]\n";          // 42

}  // namespace calib_fixtures
}  // namespace pgloc

#endif  // PGLOC_TESTS_IO_CALIB_FIXTURES_H_
