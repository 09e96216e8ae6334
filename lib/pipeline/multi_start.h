// The global solve from more than one start (issue 16, item 12):
// Gauss-Newton converges to the minimum nearest its start, so a start
// anchored at a bad fix can end in a local minimum that still meets the
// tolerances; the lowest final cost of several starts is kept. The starts
// are the front end's initial guesses (frontend/initial_guess.h).
#ifndef PGLOC_PIPELINE_MULTI_START_H_
#define PGLOC_PIPELINE_MULTI_START_H_

#include <string>
#include <vector>

#include "common/pose2.h"
#include "frontend/initial_guess.h"
#include "graph/pose_graph.h"
#include "pipeline/pipeline.h"
#include "solve/solver.h"

namespace pgloc {

// The global solve of `graph` (built from inputs.vehicle_initial, the
// primary start options.init) and, with options.multi_start, again from the
// other InitMode's guess; the graph and report of the lowest final cost are
// kept (the primary unless another is lower by more than a relative 1e-6,
// so that starts reaching the same minimum keep the primary's digits).
// Every start is reported in *starts, in the order tried.
SolverReport SolveFromStarts(const GraphInputs& inputs,
                             const std::vector<Pose2>& dr,
                             const std::vector<FixRecord>& fixes,
                             const std::vector<int>& anchors,
                             const RunOptions& options, PoseGraph* graph,
                             std::vector<SolverStart>* starts,
                             std::string* winner,
                             std::vector<std::string>* warnings);

}  // namespace pgloc

#endif  // PGLOC_PIPELINE_MULTI_START_H_
