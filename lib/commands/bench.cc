#include "commands/bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <thread>

#include "sim/simulator.h"
#include "sim/stereo_renderer.h"
#include "vo/stereo_vo.h"

namespace pgloc {

double PeakRssMiB() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0)
      return std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  }
  return 0.0;
}

namespace {

struct GlobalCase {
  GraphModel model;
  SolverOptions::Ordering ordering;
};

// G1/G2/G3 as solved (time order), and G2 with CHOLMOD's AMD for
// comparison.
std::vector<GlobalCase> GlobalCases() {
  using O = SolverOptions::Ordering;
  return {{GraphModel::kG1, O::kTime},
          {GraphModel::kG2, O::kTime},
          {GraphModel::kG3, O::kTime},
          {GraphModel::kG2, O::kAmd}};
}

const char* OrderingName(SolverOptions::Ordering o) {
  return o == SolverOptions::Ordering::kAmd ? "amd" : "time";
}

std::string CaseName(const GlobalCase& c) {
  return GraphModelName(c.model) + " " + OrderingName(c.ordering);
}

}  // namespace

LinearFit FitLine(const std::vector<std::pair<double, double>>& points) {
  LinearFit fit;
  const double n = static_cast<double>(points.size());
  if (points.empty()) return fit;
  double mx = 0.0, my = 0.0;
  for (const auto& [x, y] : points) {
    mx += x / n;
    my += y / n;
  }
  double sxx = 0.0, sxy = 0.0;
  for (const auto& [x, y] : points) {
    sxx += (x - mx) * (x - mx);
    sxy += (x - mx) * (y - my);
  }
  fit.slope = sxx > 0.0 ? sxy / sxx : 0.0;
  fit.intercept = my - fit.slope * mx;
  return fit;
}

// Stereo VO frames per second on rendered 640 x 480 pairs (an urban street
// with a gentle curve), rendered first so only the VO is timed.
Status BenchVo(const BenchOptions& o, std::ostream& log) {
  StereoRenderOptions ro;
  const StereoCalibration calib = ro.Calibration();
  std::vector<Pose2> path(1, Pose2());
  for (int i = 0; i < 400; ++i) {
    path.push_back(path.back() *
                   Pose2(1.0, 0.0, i > 150 && i < 200 ? 0.02 : 0.0));
  }
  PGLOC_ASSIGN_OR_RETURN(
      auto scene, StereoScene::AlongPath(path, StereoSceneOptions(), o.seed));
  std::vector<std::pair<cv::Mat, cv::Mat>> pairs;
  Pose2 pose(20.0, 0.0, 0.0);
  for (int k = 0; k < o.vo_frames; ++k) {
    // 10 Hz at 10 m/s along the path.
    pose = scene.PathPoseAt(20.0 + 1.0 * k);
    StereoPairOptions po;
    po.noise_seed = static_cast<uint64_t>(k) + 1;
    PGLOC_ASSIGN_OR_RETURN(auto pair, scene.RenderPair(pose, calib, po));
    pairs.emplace_back(pair.left, pair.right);
  }
  char buf[256];
  for (int threads : {1, 2}) {
    StereoVoOptions vo_options;
    vo_options.num_threads = threads;
    StereoVo vo(calib, vo_options);
    if (!vo.status().ok()) return vo.status();
    std::vector<double> ms;
    int valid = 0;
    double inliers = 0.0;
    for (size_t k = 0; k < pairs.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const StereoVoResult r =
          vo.Process(pairs[k].first, pairs[k].second, 0.1 * k);
      ms.push_back(1e3 * std::chrono::duration<double>(
                             std::chrono::steady_clock::now() - t0)
                             .count());
      if (r.valid) {
        ++valid;
        inliers += r.inliers;
      }
    }
    double sum = 0.0;
    for (double m : ms) sum += m;
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const double mean = sum / ms.size();
    std::snprintf(buf, sizeof(buf),
                  "vo 640x480 %d thread%s: %zu frames, %.1f ms/frame mean "
                  "(p50 %.1f, p99 %.1f) = %.1f frames/s; %d valid, %.0f "
                  "inliers/frame\n",
                  threads, threads == 1 ? " " : "s", ms.size(), mean,
                  sorted[sorted.size() / 2],
                  sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)],
                  1e3 / mean, valid, valid > 0 ? inliers / valid : 0.0);
    log << buf;
  }
  return Status::Ok();
}

CommandResult BenchCommand(const BenchOptions& o, const RunOptions& run,
                           std::ostream& log) {
  CommandResult out;
  char buf[512];
  if (o.vo) {
    out.status = BenchVo(o, log);
    if (!out.status.ok()) return out;
    if (!o.global && !o.hopping) return out;
  }
  log << "machine: " << std::thread::hardware_concurrency()
      << " hardware threads; solver threads " << run.solver.num_threads
      << "; global solves: the minimum of at least " << std::max(1, o.repeats)
      << " repeats (more until " << o.repeat_s << " s of solving)\n";
  // Per case (model and ordering), (graph nodes, s per iteration): of the
  // whole solve, and of the iterations alone (without taking the graph in
  // and the symbolic analysis, which run once).
  std::map<std::string, std::vector<std::pair<double, double>>> fits, loops;
  for (double km : o.km) {
    auto drive = SimulateDrive(KmDriveProfile(km), SimOptions(), o.seed);
    if (!drive.ok()) {
      out.status = drive.status();
      return out;
    }
    const double duration_s = drive->can.back().t_s - drive->can.front().t_s;
    if (o.global) {
      for (const GlobalCase& c : GlobalCases()) {
        RunOptions ro = run;
        ro.mode = BackEnd::kGlobal;
        ro.graph.model = c.model;
        ro.solver.ordering = c.ordering;
        // The fastest of the repeats, phase by phase: on a shared machine
        // the minimum is the figure least disturbed by other work.
        SolverReport best;
        double best_wall = 0.0;
        StatusOr<DriveResult> r = InvalidArgumentError("no repeat");
        double solving_s = 0.0;
        int repeats = 0;
        for (int rep = 0; rep < std::max(1, o.repeats) ||
                          (solving_s < o.repeat_s && rep < o.max_repeats);
             ++rep) {
          const auto t0 = std::chrono::steady_clock::now();
          r = RunDrive(*drive, ro);
          const double wall = std::chrono::duration<double>(
                                  std::chrono::steady_clock::now() - t0)
                                  .count();
          if (!r.ok()) {
            out.status = r.status();
            return out;
          }
          const SolverReport& s = r->solver;
          solving_s += s.time_s;
          repeats = rep + 1;
          if (rep == 0) {
            best = s;
            best_wall = wall;
            continue;
          }
          best_wall = std::min(best_wall, wall);
          best.time_s = std::min(best.time_s, s.time_s);
          best.setup_s = std::min(best.setup_s, s.setup_s);
          best.linearize_s = std::min(best.linearize_s, s.linearize_s);
          best.analyse_s = std::min(best.analyse_s, s.analyse_s);
          best.factorize_s = std::min(best.factorize_s, s.factorize_s);
          best.solve_s = std::min(best.solve_s, s.solve_s);
          best.page_faults = std::min(best.page_faults, s.page_faults);
        }
        const int it = std::max(1, best.iterations);
        const double nodes = std::max(1, r->graph_nodes);
        const double per_it = best.time_s / it;
        const double loop_it =
            (best.time_s - best.setup_s - best.analyse_s) / it;
        // Per node per iteration, us: the whole solve (taking the graph in
        // and the first linearisation included, as issue 9 counts it),
        // then by phase.
        auto us = [&](double t) { return 1e6 * t / it / nodes; };
        std::snprintf(
            buf, sizeof(buf),
            "global %s %-4s %6.1f km: %7d vehicle nodes %7d graph nodes | "
            "solve %.3f s (%d it, %.2f ms/it, %.3f us/node/it, iterations "
            "alone %.3f; setup %.3f linearize %.3f analyse %.3f factorize "
            "%.3f solve %.3f; %.2f page faults/node) | front end + solve %.3f "
            "s | %s | %d repeats | peak RSS %.0f MiB\n",
            GraphModelName(c.model).c_str(), OrderingName(c.ordering),
            r->distance_m / 1000.0, r->vehicle_nodes, r->graph_nodes,
            best.time_s, best.iterations, 1e3 * per_it, us(best.time_s),
            1e6 * loop_it / nodes, us(best.setup_s), us(best.linearize_s),
            us(best.analyse_s), us(best.factorize_s), us(best.solve_s),
            best.page_faults / nodes, best_wall,
            best.converged ? "converged" : "NOT converged", repeats,
            PeakRssMiB());
        log << buf;
        fits[CaseName(c)].push_back({nodes, per_it});
        loops[CaseName(c)].push_back({nodes, loop_it});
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
      std::snprintf(
          buf, sizeof(buf),
          "hopping %s w%g b%g l%g %6.1f km: %d windows, %d iterations | "
          "iteration p50 %.2f ms p99 %.2f ms max %.2f ms (%.0f updates/s) | "
          "window re-creation p99 %.2f ms | replay %.3f s for %.0f s of "
          "driving = %.0fx real time | peak RSS %.0f MiB\n",
          GraphModelName(ro.graph.model).c_str(), ro.hopping.window_m,
          ro.hopping.batch_m, ro.hopping.kept_m, r->distance_m / 1000.0,
          r->hopping.windows, r->hopping.iterations, 1e3 * it.p50_s,
          1e3 * it.p99_s, 1e3 * it.max_s, it.mean_s > 0 ? 1.0 / it.mean_s : 0.0,
          1e3 * re.p99_s, r->hopping.total_s, duration_s,
          duration_s / std::max(1e-9, r->hopping.total_s), PeakRssMiB());
      log << buf;
    }
  }
  for (const auto* series : {&fits, &loops}) {
    for (const auto& [name, points] : *series) {
      if (points.size() < 2) continue;
      const LinearFit fit = FitLine(points);
      double lo = 1e300, hi = 0.0;
      for (const auto& [nodes, per_it] : points) {
        lo = std::min(lo, per_it / nodes);
        hi = std::max(hi, per_it / nodes);
      }
      std::snprintf(buf, sizeof(buf),
                    "global %s fit over %zu sizes%s: time/iteration = %.3f ms "
                    "+ %.3f us x nodes; per node max/min %.2f\n",
                    name.c_str(), points.size(),
                    series == &loops ? " (iterations alone)" : "",
                    1e3 * fit.intercept, 1e6 * fit.slope,
                    hi / std::max(1e-300, lo));
      log << buf;
    }
  }
  return out;
}

}  // namespace pgloc
