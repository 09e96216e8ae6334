// The initial guess and the global multi-start (issue 16, item 12): with the
// gate off, fixes 200 m off must not anchor the dead reckoning, and the
// solve keeps the lowest final cost of its starts.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "common/angles.h"
#include "frontend/initial_guess.h"
#include "geo/utm.h"
#include "pipeline/multi_start.h"
#include "pipeline/outputs.h"
#include "sim/random.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace pgloc {
namespace {

constexpr double kOutlierM = 200.0;

Drive Simulated() {
  auto sim =
      SimulateDrive(ShortSuite().at(1), SimOptions(), SuiteDriveSeed(1, 1));
  EXPECT_TRUE(sim.ok()) << sim.status().message();
  return *sim;
}

// Multipath episodes: from the 20th fix on, every 15th fix and the two
// after it moved 200 m, in one random direction per episode, their epx/epy
// unchanged (the receiver does not know). *planted: their times.
Drive WithOutliers(Drive d, std::set<double>* planted) {
  const UtmProjector utm(
      StandardZone(d.gnss.front().lat_deg, d.gnss.front().lon_deg));
  Rng rng(42);
  for (size_t first = 20; first + 3 < d.gnss.size(); first += 15) {
    const double a = rng.Uniform(0.0, 2.0 * M_PI);
    for (size_t i = first; i < first + 3; ++i) {
      GnssFix& f = d.gnss[i];
      Eigen::Vector2d p;
      EXPECT_TRUE(utm.Forward(f.lat_deg, f.lon_deg, &p));
      p += kOutlierM * Eigen::Vector2d(std::cos(a), std::sin(a));
      EXPECT_TRUE(utm.Reverse(p, &f.lat_deg, &f.lon_deg));
      planted->insert(f.t_s);
    }
  }
  return d;
}

RunOptions GateOff() {
  RunOptions o;
  o.gate.mode = GateMode::kOff;
  return o;
}

// The fixes (all accepted, as with the gate off) and the dead reckoning at
// their nodes, as RunDrive builds them.
void FixesAndDeadReckoning(const Drive& d, const RunOptions& o,
                           std::vector<FixRecord>* fixes,
                           std::vector<Pose2>* dr) {
  const UtmProjector utm(
      StandardZone(d.gnss.front().lat_deg, d.gnss.front().lon_deg));
  std::vector<double> times;
  for (const GnssFix& g : d.gnss) {
    bool defaulted = false;
    FixRecord f;
    Status error;
    ASSERT_TRUE(MakeFixRecord(g, utm, o, "test", &defaulted, &f, &error))
        << error.message();
    fixes->push_back(f);
    times.push_back(g.t_s);
  }
  auto chain = BuildOdometryChain(d.can, times, o.odometry);
  ASSERT_TRUE(chain.ok()) << chain.status().message();
  for (const OdometryNode& n : chain->nodes) dr->push_back(n.world_T_vehicle);
  for (size_t i = 0; i < fixes->size(); ++i) {
    (*fixes)[i].vehicle = chain->node_of_request[i];
    (*fixes)[i].gate.accepted = true;
  }
}

// The graph inputs RunDrive builds from `fixes` and the CAN (no VO), with
// vehicle_initial left empty.
GraphInputs Inputs(const Drive& d, const RunOptions& o,
                   const std::vector<FixRecord>& fixes) {
  std::vector<double> times;
  for (const GnssFix& g : d.gnss) times.push_back(g.t_s);
  auto chain = BuildOdometryChain(d.can, times, o.odometry);
  EXPECT_TRUE(chain.ok());
  GraphInputs in;
  for (const OdometryNode& n : chain->nodes) {
    in.vehicle_t_s.push_back(n.t_s);
    in.vehicle_distance_m.push_back(n.distance_m);
  }
  for (const OdometryEdge& e : chain->edges) {
    const double duration =
        e.can_duration_s >= 0.0
            ? e.can_duration_s
            : chain->nodes[e.to].t_s - chain->nodes[e.from].t_s;
    in.odometry.push_back({e.from, e.to, e.from_T_to, e.information, duration,
                           e.standstill || e.across_gap || duration <= 0.0});
  }
  for (const FixRecord& f : fixes)
    if (f.vehicle >= 0 && f.gate.accepted)
      in.gnss.push_back(
          {f.vehicle, f.utm_m, GnssInformation(f.epx_m, f.epy_m)});
  return in;
}

// Vehicle poses from the truth: positions interpolated at the node times,
// headings along the truth track (kept through standstills).
std::vector<Pose2> TruthStart(const Drive& d, const std::vector<double>& t_s) {
  const UtmProjector utm(
      StandardZone(d.gnss.front().lat_deg, d.gnss.front().lon_deg));
  std::vector<double> tt;
  std::vector<Eigen::Vector2d> xy;
  for (const TruthSample& s : d.truth) {
    tt.push_back(s.t_s);
    Eigen::Vector2d e;
    EXPECT_TRUE(utm.Forward(s.lat_deg, s.lon_deg, &e));
    xy.push_back(e);
  }
  auto at = [&](double t) {
    const size_t k = std::clamp<size_t>(
        std::lower_bound(tt.begin(), tt.end(), t) - tt.begin(), 1,
        tt.size() - 1);
    const double f =
        std::clamp((t - tt[k - 1]) / (tt[k] - tt[k - 1]), 0.0, 1.0);
    return Eigen::Vector2d(xy[k - 1] + f * (xy[k] - xy[k - 1]));
  };
  std::vector<Pose2> out;
  double yaw = 0.0;
  for (double t : t_s) {
    const Eigen::Vector2d v = at(t + 1.0) - at(t - 1.0);
    if (v.norm() > 0.5) yaw = std::atan2(v.y(), v.x());
    const Eigen::Vector2d p = at(t);
    out.push_back(Pose2(p.x(), p.y(), yaw));
  }
  return out;
}

TEST(InitTest, PlantedOutliersAreNotAnchors) {
  std::set<double> planted;
  const Drive d = WithOutliers(Simulated(), &planted);
  ASSERT_GT(planted.size(), 20u);
  std::vector<FixRecord> fixes;
  std::vector<Pose2> dr;
  FixesAndDeadReckoning(d, GateOff(), &fixes, &dr);
  const std::vector<int> anchors = ConsistentAnchors(fixes, dr, GateOff());
  int outliers = 0, good = 0, good_kept = 0;
  for (const FixRecord& f : fixes)
    if (f.vehicle >= 0 && planted.count(f.t_s) == 0) ++good;
  for (int i : anchors) {
    if (planted.count(fixes[i].t_s) > 0)
      ++outliers;
    else
      ++good_kept;
  }
  EXPECT_EQ(outliers, 0);
  // Good fixes stay anchors (a few next to the simulator's own multipath
  // episodes may go).
  EXPECT_GT(good_kept, 0.95 * good) << good_kept << " of " << good;
}

TEST(InitTest, GateOffWithOutliersReachesTheGlobalMinimum) {
  std::set<double> planted;
  const Drive d = WithOutliers(Simulated(), &planted);
  const RunOptions o = GateOff();
  std::vector<FixRecord> fixes;
  std::vector<Pose2> dr;
  FixesAndDeadReckoning(d, o, &fixes, &dr);
  const GraphInputs base = Inputs(d, o, fixes);
  std::vector<std::string> warnings;
  auto solve = [&](const std::vector<Pose2>& initial) {
    GraphInputs in = base;
    in.vehicle_initial = initial;
    PoseGraph g = BuildPoseGraph(in, o.graph);
    return SolvePoseGraph(o.solver, &g);
  };
  // The best start there is: the truth.
  const SolverReport from_truth = solve(TruthStart(d, base.vehicle_t_s));
  ASSERT_TRUE(from_truth.converged) << from_truth.message;
  // Anchored at every fix (before issue 16): the 200 m episodes bend the
  // guess into a local minimum (measured: cost 1.345e6 vs 1.0016e6).
  std::vector<int> all;
  for (size_t i = 0; i < fixes.size(); ++i)
    if (fixes[i].vehicle >= 0) all.push_back(static_cast<int>(i));
  const SolverReport every_fix = solve(InitialGuess(
      dr, base.vehicle_t_s, fixes, all, InitMode::kGnssAnchored, o, &warnings));
  // Anchored at the consistent fixes, then both starts.
  const std::vector<int> anchors = ConsistentAnchors(fixes, dr, o);
  GraphInputs in = base;
  in.vehicle_initial = InitialGuess(dr, in.vehicle_t_s, fixes, anchors,
                                    InitMode::kGnssAnchored, o, &warnings);
  PoseGraph g = BuildPoseGraph(in, o.graph);
  std::vector<SolverStart> starts;
  std::string winner;
  const SolverReport r = SolveFromStarts(in, dr, fixes, anchors, o, &g, &starts,
                                         &winner, &warnings);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_LE(starts[0].final_cost, from_truth.final_cost * (1.0 + 1e-6))
      << "robust anchors";
  EXPECT_LE(r.final_cost, from_truth.final_cost * (1.0 + 1e-6));
  EXPECT_GT(every_fix.final_cost, 1.01 * from_truth.final_cost)
      << "the planted outliers no longer mislead the old anchoring: make "
         "them harder";
  // RunDrive reports both starts and keeps the lowest cost.
  auto run = RunDrive(d, o);
  ASSERT_TRUE(run.ok()) << run.status().message();
  EXPECT_TRUE(run->solver.converged) << run->solver.message;
  EXPECT_GE(run->anchors_dropped, static_cast<int>(planted.size()));
  ASSERT_EQ(run->starts.size(), 2u);
  EXPECT_EQ(run->starts[0].init, "gnss_anchored");
  EXPECT_EQ(run->starts[1].init, "odometry");
  double lowest = run->starts[0].final_cost;
  for (const SolverStart& s : run->starts)
    lowest = std::min(lowest, s.final_cost);
  EXPECT_LE(run->solver.final_cost, lowest * (1.0 + 1e-6));
  EXPECT_FALSE(run->start.empty());
  // metrics.json says which start won and what each reached.
  const std::string dir = testutil::UniqueTempPath("pgloc_init_test").string();
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(WriteRunOutputs(*run, o, dir).ok());
  std::ifstream file(dir + "/metrics.json");
  const std::string json((std::istreambuf_iterator<char>(file)),
                         std::istreambuf_iterator<char>());
  std::filesystem::remove_all(dir);
  EXPECT_NE(json.find("\"start\":\"" + run->start + "\""), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"starts\":[{\"init\":\"gnss_anchored\""),
            std::string::npos);
  EXPECT_NE(json.find("{\"init\":\"odometry\""), std::string::npos);
}

TEST(InitTest, TheLowestCostStartWins) {
  // A primary start in a wrong minimum: the right positions with every
  // heading reversed (the heading gradient is zero there, so Gauss-Newton
  // "converges" near it). The other start (gnss_anchored) is right;
  // SolveFromStarts must keep it and say so.
  const Drive d = Simulated();
  RunOptions o;
  std::vector<FixRecord> fixes;
  std::vector<Pose2> dr;
  FixesAndDeadReckoning(d, o, &fixes, &dr);
  const std::vector<int> anchors = ConsistentAnchors(fixes, dr, o);
  ASSERT_GT(anchors.size(), 100u);
  GraphInputs in = Inputs(d, o, fixes);
  std::vector<std::string> warnings;
  in.vehicle_initial = InitialGuess(dr, in.vehicle_t_s, fixes, anchors,
                                    InitMode::kGnssAnchored, o, &warnings);
  GraphInputs flipped = in;
  for (Pose2& p : flipped.vehicle_initial)
    p.yaw_rad = WrapAngle(p.yaw_rad + M_PI);
  PoseGraph graph = BuildPoseGraph(flipped, o.graph);
  o.init = InitMode::kOdometry;  // the label of the (bad) primary
  std::vector<SolverStart> starts;
  std::string winner;
  warnings.clear();
  const SolverReport r = SolveFromStarts(in, dr, fixes, anchors, o, &graph,
                                         &starts, &winner, &warnings);
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_GT(starts[0].final_cost, 2.0 * starts[1].final_cost)
      << starts[0].final_cost << " " << starts[1].final_cost;
  EXPECT_EQ(winner, "gnss_anchored");
  EXPECT_EQ(r.final_cost, starts[1].final_cost);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_TRUE(starts[0].converged);  // a wrong minimum that "converged"
  EXPECT_NE(warnings[0].find("kept gnss_anchored"), std::string::npos)
      << warnings[0];
  // The graph returned is the winner's: its nodes near the fixes.
  const Pose2& p =
      graph.nodes[graph.vehicle_nodes[fixes[anchors[50]].vehicle]].world_T_node;
  EXPECT_LT((p.Translation() - fixes[anchors[50]].utm_m).norm(), 20.0);
  // Without multi-start the bad primary is all there is.
  PoseGraph single = BuildPoseGraph(flipped, o.graph);
  o.multi_start = false;
  starts.clear();
  SolveFromStarts(in, dr, fixes, anchors, o, &single, &starts, &winner,
                  &warnings);
  EXPECT_EQ(starts.size(), 1u);
  EXPECT_EQ(winner, "odometry");
}

}  // namespace
}  // namespace pgloc
