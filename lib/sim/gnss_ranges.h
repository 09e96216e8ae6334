// Simulated GPS + GLONASS pseudoranges for a simulated drive, with a street
// canyon that blocks satellites and reflected groups whose ranges agree with
// each other (issue 18): the tightly-coupled mode and the fix gates are
// checked on a canyon drive nobody tuned on.
//
// Sky: circular orbits of two Walker-like constellations, not a fixed sky,
// so that elevations and azimuths move as they do (a few degrees over a
// 5-min drive) and the geometry differs from drive to drive:
//   - GPS: 6 planes x 4 satellites, inclination 55 deg, radius 26 559.7 km
//     (half a sidereal day);
//   - GLONASS: 3 planes x 8 satellites, inclination 64.8 deg, radius
//     25 508 km (11 h 15 min 44 s).
// Orbits are Keplerian circles in an inertial frame, rotated into ECEF by
// the Earth's rotation; the constellations' phase and the Earth's rotation
// angle at the start are drawn from the seed. Ranges are generated with the
// measurement model of lib/gnss/spp.h (satellite at transmission time,
// Sagnac-rotated into the reception frame), so that a range at truth with no
// noise and no bias is exactly what SolveSpp expects; that model differs
// from the exact light-time solution by less than 1 mm.
//
// Receiver clock: one bias per system, c*dt in metres: GPS starts uniform in
// +-clock_initial_max_m, drifts at a TCXO-like rate (N(0, sigma) m/s, with a
// random walk on the drift); GLONASS = GPS + a constant inter-system bias.
//
// Noise: white, sigma^2 = f_sys^2 * c * 10^(-C/N0 / 10) (the SIGMA-epsilon
// model SppOptions uses, f_GLONASS = 1.5), with C/N0 falling from zenith to
// horizon and attenuated on reflected signals; plus a slowly varying
// multipath term per satellite (first-order Gauss-Markov).
//
// Street canyon: the receiver is at the middle of a street of width W along
// the vehicle's heading, between buildings of height H. A satellite whose
// azimuth makes the angle phi with the street is blocked below the mask
// elevation atan(2 H |sin phi| / W): low satellites across the street are
// not received (along the street nothing blocks). Urban canyon and urban
// legs have their own H and W; highway and rural are open sky.
//
// Reflected groups (the mechanism issue 18 is about): a few times per
// drive, on urban and canyon legs, a reflecting facade appears at distance D
// on one side of the street (normal n); for 10-20 s, 2-4 satellites on the
// other side are received only by their reflection off it. A reflected
// range is the range to the receiver's mirror image, rx + 2 D n, so the
// group's ranges agree with each other (they all point to the mirror image)
// and the NLOS bias of each is 2 D cos(el) |cos(az - az_n)|, kept within
// [bias_min_m, bias_max_m] by the choice of satellites. SPP on such an epoch
// is pulled towards the mirror image, consistently for the whole episode.
#ifndef PGLOC_SIM_GNSS_RANGES_H_
#define PGLOC_SIM_GNSS_RANGES_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "core/drive.h"
#include "gnss/spp.h"
#include "sim/simulator.h"

namespace pgloc {

struct SimRangeOptions {
  // ---- Sky ----
  bool gps = true;                   // -, simulate GPS (6 x 4 satellites)
  bool glonass = true;               // -, simulate GLONASS (3 x 8 satellites)
  double elevation_mask_deg = 10.0;  // deg, [0, 60]: below it, not tracked
                                     // (open sky too)

  // ---- Receiver clock (per system) ----
  double clock_initial_max_m = 1e5;     // m, [0, 3e5]: |c dt| at the start,
                                        // uniform (up to 1 ms)
  double clock_drift_sigma_mps = 30.0;  // m/s, [0, 1e3]: TCXO frequency
                                        // offset, 1 sigma (0.1 ppm = 30 m/s)
  double clock_drift_walk_mps_per_sqrts = 0.05;  // m/s/sqrt(s), [0, 10]:
                                                 // random walk of the drift
  double glonass_isb_max_m = 30.0;  // m, [0, 1e3]: GLONASS - GPS clock
                                    // (inter-system bias), uniform +-

  // ---- Signal and noise ----
  double cn0_zenith_dbhz = 47.0;      // dB-Hz, (10, 60]: C/N0 at 90 deg
  double cn0_horizon_dbhz = 34.0;     // dB-Hz, (10, cn0_zenith]: C/N0 at 0 deg
                                      // (linear in sin(el) in between)
  double cn0_noise_db = 1.5;          // dB, [0, 10]: per-epoch C/N0 scatter
  double nlos_attenuation_db = 5.0;   // dB, [0, 30]: C/N0 loss of a
                                      // reflected signal
  double sigma_cn0_m2hz = 1.61e4;     // m^2 Hz, (0, 1e6]: c of the
                                      // SIGMA-epsilon model (GPS C/A)
  double glonass_sigma_factor = 1.5;  // -, [1, 10]: f_GLONASS
  double multipath_sigma_m = 0.5;     // m, [0, 20]: line-of-sight multipath,
                                      // Gauss-Markov per satellite, 1 sigma
  double multipath_tau_s = 10.0;      // s, (0, 3600]: its correlation time

  // ---- Street canyon (mask elevation atan(2 H |sin phi| / W)) ----
  double canyon_building_height_m = 25.0;  // m, [0, 300]: urban canyon H
  double canyon_street_width_m = 24.0;     // m, (0, 200]: urban canyon W
  double urban_building_height_m = 12.0;   // m, [0, 300]: urban H
  double urban_street_width_m = 22.0;      // m, (0, 200]: urban W

  // ---- Reflected groups (urban and urban-canyon legs) ----
  double episode_gap_min_s = 15.0;  // s, [0, 3600]: between two episodes
  double episode_gap_max_s = 45.0;  // s, [gap_min, 3600] (the first starts
                                    // this long after the first moving epoch)
  double episode_min_s = 10.0;      // s, (0, 600]: length of an episode
  double episode_max_s = 20.0;      // s, [episode_min, 600]
  int group_min = 2;                // -, [1, 10]: reflected satellites
  int group_max = 4;                // -, [group_min, 10]
  double bias_min_m = 10.0;         // m, (0, 500]: NLOS bias of a member
  double bias_max_m = 60.0;         // m, [bias_min, 500]   (at its start)
  double reflector_distance_min_m = 10.0;  // m, (0, 500]: D, facade distance
  double reflector_distance_max_m = 35.0;  // m, [min, 500]

  bool IsValid(std::string* error) const;
};

// What the simulator knows about one simulated range.
struct SimRangeTruth {
  Eigen::Vector3d receiver_ecef_m = Eigen::Vector3d::Zero();  // true antenna
  double geometric_m = 0.0;  // |Sagnac(sat) - rx|, the line-of-sight range
  double clock_m = 0.0;      // receiver clock of the satellite's system
  double nlos_bias_m = 0.0;  // range via the reflector - geometric (0: LOS)
  double noise_m = 0.0;      // white + multipath noise added
  int episode = -1;          // index into SimRangeReport::episodes, -1: LOS
};

struct SimReflectionEpisode {
  double start_s = 0.0;               // s, first epoch
  double end_s = 0.0;                 // s, last epoch
  double reflector_distance_m = 0.0;  // m, D
  // Mirror-image offset 2 D n, east / north [m].
  Eigen::Vector2d image_offset_en_m = Eigen::Vector2d::Zero();
  std::vector<SatelliteId> satellites;  // the group
  double max_bias_m = 0.0;  // m, largest bias of a member over the episode
};

struct SimRangeReport {
  // Parallel to Drive::pseudoranges: truth[k][j] for range j of epoch k.
  std::vector<std::vector<SimRangeTruth>> truth;
  std::vector<SimReflectionEpisode> episodes;
  int blocked = 0;    // satellite-epochs above the mask hidden by buildings
  int reflected = 0;  // ranges carrying an NLOS bias
};

// Adds pseudoranges at every truth epoch of `sim` (1 Hz, none under a
// structure), replaces its fixes by pgloc's own SPP on them (SppOptions(),
// as LoadDrive does for smartLoc) and recomputes gnss_truth. Deterministic
// for a seed. InvalidArgument for bad options; report may be null.
Status AddSimulatedPseudoranges(const SimRangeOptions& options, uint64_t seed,
                                SimulatedDrive* sim, SimRangeReport* report);

// The regression gate's canyon drive: ~4 min, urban canyon / urban /
// urban canyon, starting in Berlin (52.51 N, 13.38 E).
DriveProfile CanyonDriveProfile();

// SimulateDriveWithTruth + AddSimulatedPseudoranges (seed streams derived
// from `seed`).
StatusOr<SimulatedDrive> SimulateCanyonDrive(const DriveProfile& profile,
                                             const SimOptions& options,
                                             const SimRangeOptions& ranges,
                                             uint64_t seed,
                                             SimRangeReport* report);

}  // namespace pgloc

#endif  // PGLOC_SIM_GNSS_RANGES_H_
