// `pgloc run --mode hopping --stream` (issue 4): the online hopping-window
// run of a pgloc v1 drive folder with memory bounded by the window, not by
// the drive. The data path of the architecture sketch, one item at a time:
//
//   can.csv, gnss.csv, rtk.csv read row by row (PglocDriveStream)
//     -> merged in time order (a fix is handed to the odometry before the
//        first CAN sample at or after it)
//     -> FrontEnd (front_end.h, the batch run's too): OdometryStream
//        (BuildOdometryChain's node rules), GateStream (the causal outlier
//        gate), the online start
//     -> PoseGraphBuilder (G1/G2/G3 items as they are emitted)
//     -> HoppingWindowStream (drops what left the window for good)
//     -> trajectory rows (online, window-final) and fixes.csv rows written
//        as produced to temporary files, renamed at the end; the paper's
//        metrics from running sums.
//
// What is held: one row per file, the odometry state since the last node,
// the last two fixes, the accepted fixes of the last 120 s until the
// window starts, the window, and the vehicles (time, pending PPS epochs)
// between their online and window-final poses, i.e. a window's worth.
//
// Results equal the batch `pgloc run --mode hopping` (RunDrive on
// ReadPglocDrive): same fixes.csv, trajectory.csv and
// trajectory_window_final.csv bytes, same metrics except Prec to ~1e-12
// relative (one pass: sums shifted by the first error instead of
// ComputeMetrics' second pass over the errors) and the timings. A vehicle
// is handed to the window once the odometry edge leaving it exists (it
// decides whether a new yaw-rate bias state starts there, which the batch
// graph knows), so each online pose is produced one node (<= 1.5 m or 5
// deg, or one fix interval) later than the car could: the value is the
// same, nothing after it is used.
//
// Not streamed (an error says so): gpsd gnss.json, smartLoc/KITTI folders,
// foreign-log overrides (--can, --gnss, --truth), --vo and --odometry
// svo+can. Not written: the ecosystem files of a batch run (TUM, KITTI,
// GeoJSON, KML, g2o), which need the whole trajectory.
#ifndef PGLOC_PIPELINE_STREAM_RUN_H_
#define PGLOC_PIPELINE_STREAM_RUN_H_

#include <ostream>
#include <string>

#include "common/status.h"
#include "pipeline/pipeline.h"
#include "sim/simulator.h"

namespace pgloc {

// Runs the drive in `folder` (options.mode must be kHopping) and writes
// out_dir/trajectory.csv, trajectory_window_final.csv and fixes.csv (each
// streamed to a temporary name, renamed only when the whole run succeeded).
// The result holds the scalars of a batch DriveResult (metrics, counters,
// solver, hopping counters and timings, warnings); its per-node and
// per-fix vectors (t_s, world_T_vehicle, fixes, graph, truth, the scored
// tracks' epoch lists, hopping.online ...) stay empty.
StatusOr<DriveResult> StreamHoppingRun(const std::string& folder,
                                       const LoadOptions& load,
                                       const RunOptions& options,
                                       const std::string& out_dir);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_STREAM_RUN_H_
