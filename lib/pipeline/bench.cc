#include "pipeline/bench.h"

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <fstream>
#include <thread>
#include <string>

#include "sim/simulator.h"

namespace pgloc {

double PeakRssMiB() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

namespace {

// Rural and highway legs alternating, about km kilometres.
DriveProfile BenchProfile(double km) {
  DriveProfile p;
  p.name = "bench-" + std::to_string(static_cast<int>(km)) + "km";
  p.environment = "Rural, Highway";
  double left_s = km * 1000.0 / 15.5;  // measured: ~15.5 m/s with stops
  bool highway = false;
  while (left_s > 0) {
    DriveLeg l;
    l.environment = highway ? Environment::kHighway : Environment::kRural;
    l.duration_s = std::min(left_s, 600.0);
    l.underpasses = highway ? 1 : 0;
    p.legs.push_back(l);
    left_s -= l.duration_s;
    highway = !highway;
  }
  return p;
}

}  // namespace

CommandResult BenchCommand(const BenchOptions& o, const RunOptions& run,
                           std::ostream& log) {
  CommandResult out;
  char buf[512];
  log << "machine: " << std::thread::hardware_concurrency()
      << " hardware threads; solver threads " << run.solver.num_threads << "\n";
  for (double km : o.km) {
    auto drive = SimulateDrive(BenchProfile(km), SimOptions(), o.seed);
    if (!drive.ok()) {
      out.status = drive.status();
      return out;
    }
    const double duration_s = drive->can.back().t_s - drive->can.front().t_s;
    if (o.global) {
      for (GraphModel m : {GraphModel::kG1, GraphModel::kG2, GraphModel::kG3}) {
        RunOptions ro = run;
        ro.mode = BackEnd::kGlobal;
        ro.graph.model = m;
        const auto t0 = std::chrono::steady_clock::now();
        auto r = RunDrive(*drive, ro);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!r.ok()) {
          out.status = r.status();
          return out;
        }
        const double per_it = r->solver.time_s / std::max(1, r->solver.iterations);
        std::snprintf(buf, sizeof(buf),
                      "global %s %6.1f km: %7d vehicle nodes %7d graph nodes | solve %.3f s "
                      "(%d it, %.2f ms/it, %.3f us/node/it) | front end + solve %.3f s | "
                      "%s | peak RSS %.0f MiB\n",
                      GraphModelName(m).c_str(), r->distance_m / 1000.0,
                      r->vehicle_nodes, r->graph_nodes, r->solver.time_s,
                      r->solver.iterations, 1e3 * per_it,
                      1e6 * per_it / std::max(1, r->graph_nodes), wall,
                      r->solver.converged ? "converged" : "NOT converged",
                      PeakRssMiB());
        log << buf;
      }
    }
    if (o.hopping) {
      RunOptions ro = run;
      ro.mode = BackEnd::kHopping;
      auto r = RunDrive(*drive, ro);
      if (!r.ok()) {
        out.status = r.status();
        return out;
      }
      const TimingStats it = Summarise(r->hopping.iteration_s);
      const TimingStats re = Summarise(r->hopping.recreation_s);
      std::snprintf(buf, sizeof(buf),
                    "hopping %s w%g b%g l%g %6.1f km: %d windows, %d iterations | "
                    "iteration p50 %.2f ms p99 %.2f ms max %.2f ms (%.0f updates/s) | "
                    "window re-creation p99 %.2f ms | replay %.3f s for %.0f s of "
                    "driving = %.0fx real time | peak RSS %.0f MiB\n",
                    GraphModelName(ro.graph.model).c_str(), ro.hopping.window_m,
                    ro.hopping.batch_m, ro.hopping.kept_m, r->distance_m / 1000.0,
                    r->hopping.windows, r->hopping.iterations, 1e3 * it.p50_s,
                    1e3 * it.p99_s, 1e3 * it.max_s,
                    it.mean_s > 0 ? 1.0 / it.mean_s : 0.0, 1e3 * re.p99_s,
                    r->hopping.total_s, duration_s,
                    duration_s / std::max(1e-9, r->hopping.total_s), PeakRssMiB());
      log << buf;
    }
  }
  return out;
}

}  // namespace pgloc
