// `pgloc bench`: figures, not pass/fail. Simulated drives of the given
// lengths; global G1/G2/G3 (time per Gauss-Newton iteration, to convergence,
// per-node cost) and the hopping-window replay (update latency p50/p99,
// updates per second, real-time factor), with the process's peak RSS; and
// the stereo VO's frame rate on rendered 640 x 480 pairs, 1 and 2 threads.
#ifndef PGLOC_PIPELINE_BENCH_H_
#define PGLOC_PIPELINE_BENCH_H_

#include <ostream>
#include <vector>

#include "pipeline/commands.h"

namespace pgloc {

struct BenchOptions {
  std::vector<double> km = {1, 10, 100};  // simulated drive lengths, km
  bool global = true;                     // run the global models
  bool hopping = true;                    // run the hopping replay
  bool vo = true;                         // stereo VO frame rate
  int vo_frames = 150;                    // rendered 640 x 480 pairs, count
  uint64_t seed = 1;
};

// Peak resident set size of this process so far, MiB (VmHWM).
double PeakRssMiB();

CommandResult BenchCommand(const BenchOptions& options, const RunOptions& run,
                           std::ostream& log);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_BENCH_H_
