#include "pipeline/multi_start.h"

#include <cstdio>
#include <utility>

namespace pgloc {

SolverReport SolveFromStarts(
    const GraphInputs& inputs, const std::vector<Pose2>& dr,
    const std::vector<FixRecord>& fixes, const std::vector<int>& anchors,
    const RunOptions& o, PoseGraph* graph, std::vector<SolverStart>* starts,
    std::string* winner, std::vector<std::string>* warnings) {
  auto record = [&](InitMode mode, const SolverReport& r) {
    SolverStart s;
    s.init = InitModeName(mode);
    s.initial_cost = r.initial_cost;
    s.final_cost = r.final_cost;
    s.iterations = r.iterations;
    s.converged = r.converged;
    s.usable = r.usable;
    s.time_s = r.time_s;
    starts->push_back(s);
  };
  // A usable result beats an unusable one, a converged one an unconverged
  // one; then the lower cost (by more than a relative 1e-6: the same
  // minimum reached twice keeps the first start's digits).
  auto better = [](const SolverReport& a, const SolverReport& b) {
    if (a.usable != b.usable) return a.usable;
    if (a.converged != b.converged) return a.converged;
    return a.final_cost < b.final_cost * (1.0 - 1e-6);
  };
  SolverReport best = SolvePoseGraph(o.solver, graph);
  record(o.init, best);
  *winner = InitModeName(o.init);
  if (!o.multi_start) return best;
  double total_s = best.time_s;
  const InitMode other = o.init == InitMode::kOdometry ? InitMode::kGnssAnchored
                                                       : InitMode::kOdometry;
  GraphInputs in = inputs;
  std::vector<std::string> ignored;  // the primary start said them already
  in.vehicle_initial =
      InitialGuess(dr, in.vehicle_t_s, fixes, anchors, other, o, &ignored);
  PoseGraph candidate = BuildPoseGraph(in, EffectiveGraphOptions(o));
  const SolverReport r = SolvePoseGraph(o.solver, &candidate);
  record(other, r);
  total_s += r.time_s;
  if (better(r, best)) {
    char buf[256];
    std::snprintf(buf, sizeof(buf),
                  "initial guess %s ended at cost %.6g, %s at %.6g: kept "
                  "%s (the other start found a local minimum)",
                  winner->c_str(), best.final_cost, InitModeName(other).c_str(),
                  r.final_cost, InitModeName(other).c_str());
    warnings->push_back(buf);
    best = r;
    *graph = std::move(candidate);
    *winner = InitModeName(other);
  } else if (r.usable && best.usable &&
             r.final_cost > best.final_cost * (1.0 + 1e-6)) {
    char buf[256];
    std::snprintf(buf, sizeof(buf),
                  "initial guess %s ended at cost %.6g, %s at %.6g: kept %s",
                  InitModeName(other).c_str(), r.final_cost, winner->c_str(),
                  best.final_cost, winner->c_str());
    warnings->push_back(buf);
  }
  best.time_s = total_s;
  return best;
}

}  // namespace pgloc
