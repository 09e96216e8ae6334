// `pgloc bench`: figures, not pass/fail. Simulated drives of the given
// lengths; global G1/G2/G3 (time per Gauss-Newton iteration, to convergence,
// per-node cost by phase, and a line fitted to time per iteration against
// nodes; G2 also with CHOLMOD's AMD ordering) and the hopping-window replay
// (update latency p50/p99, updates per second, real-time factor), with the
// process's peak RSS; and the stereo VO's frame rate on rendered 640 x 480
// pairs, 1 and 2 threads.
#ifndef PGLOC_COMMANDS_BENCH_H_
#define PGLOC_COMMANDS_BENCH_H_

#include <ostream>
#include <utility>
#include <vector>

#include "commands/commands.h"

namespace pgloc {

struct BenchOptions {
  std::vector<double> km = {1, 10, 100};  // simulated drive lengths, km
  bool global = true;                     // run the global models
  bool hopping = true;                    // run the hopping replay
  bool vo = true;                         // stereo VO frame rate
  int vo_frames = 150;                    // rendered 640 x 480 pairs, count
  uint64_t seed = 1;
  // Global solves: each is run at least `repeats` times, and again while
  // the runs so far took under repeat_s of solving (up to max_repeats), and
  // the fastest kept, phase by phase: a shared machine's load only ever
  // adds time, and small drives are cheap to repeat.
  int repeats = 5;
  double repeat_s = 2.0;  // s of solving per case
  int max_repeats = 100;
};

// Least-squares line y = intercept + slope x; the bench fits time per
// iteration (s) against graph nodes, so the slope is the per-node cost and
// the intercept the fixed overhead that inflates small drives' per-node
// figure.
struct LinearFit {
  double slope = 0.0;
  double intercept = 0.0;
};
LinearFit FitLine(const std::vector<std::pair<double, double>>& points);

// Peak resident set size of this process so far, MiB (VmHWM).
double PeakRssMiB();

CommandResult BenchCommand(const BenchOptions& options, const RunOptions& run,
                           std::ostream& log);

}  // namespace pgloc

#endif  // PGLOC_COMMANDS_BENCH_H_
