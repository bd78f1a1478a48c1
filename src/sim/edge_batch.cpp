// Edge energies of many edges in parallel, nominal where exact, RK4 elsewhere.
#include "armplan/sim/edge_batch.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>

#include "../util/parallel.hpp"
#include "armplan/error.hpp"

namespace armplan {

EdgeEnergies simulateEdges(const EdgeSimulator& sim,
                           const Eigen::Ref<const Eigen::MatrixXd>& configs,
                           std::span<const EdgeEndpoints> edges, int threads,
                           const BatchProgress& progress) {
  const int n = sim.model().dof();
  if (configs.rows() != n)
    throw Error("simulateEdges: expected configurations with " + std::to_string(n) + " rows, got " +
                std::to_string(configs.rows()));
  if (threads < 0) throw Error("simulateEdges: threads must be >= 0");
  const auto nodes = configs.cols();
  for (size_t e = 0; e < edges.size(); ++e)
    if (edges[e].from < 0 || edges[e].from >= nodes || edges[e].to < 0 || edges[e].to >= nodes)
      throw Error("simulateEdges: edge " + std::to_string(e) + " has an endpoint outside [0, " +
                  std::to_string(nodes) + ")");

  EdgeEnergies out;
  out.dof = n;
  out.status.assign(edges.size(), EdgeStatus::Ok);
  out.energy.assign(edges.size(), 0.0);
  out.duration.assign(edges.size(), 0.0);
  out.settle.assign(edges.size(), 0.0);
  out.peak_current.assign(edges.size(), 0.0);
  out.joint_energy.assign(edges.size() * static_cast<size_t>(n), 0.0);
  out.simulated.assign(edges.size(), 1);
  const bool nominal = sim.simulation().evaluation != EnergyEvaluation::Eager;
  // Lazy evaluation plans with every nominal value and simulates the paths; fast keeps only
  // the exact ones.
  const bool inexact_ok = sim.simulation().evaluation == EnergyEvaluation::Lazy;

  // An edge followed by its reverse (a roadmap's directed pairs) is priced with it, from one
  // set of inverse-dynamics calls; the values equal separate calls', so the grouping is free.
  auto reverseFollows = [&](size_t e) {
    return e + 1 < edges.size() && edges[e + 1].from == edges[e].to &&
           edges[e + 1].to == edges[e].from;
  };
  auto take = [&](size_t e, const NominalEnergy& q) {
    if (!(q.ok() && (q.exact || inexact_ok))) return false;
    out.energy[e] = q.energy;
    out.duration[e] = q.duration;
    out.simulated[e] = 0;
    for (int j = 0; j < n; ++j)
      out.joint_energy[e * static_cast<size_t>(n) + static_cast<size_t>(j)] = q.joint_energy[j];
    return true;
  };
  tbb::enumerable_thread_specific<EdgeWorkspace> workspaces([&sim] { return EdgeWorkspace(sim); });
  tbb::task_arena& arena = detail::sharedArena(threads);
  const size_t chunk = progress ? std::max<size_t>(256, edges.size() / 100) : edges.size();
  for (size_t begin = 0; begin < edges.size(); begin += chunk) {
    const size_t end = std::min(edges.size(), begin + chunk);
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<size_t>(begin, end, 4), [&](const tbb::blocked_range<size_t>& r) {
            EdgeWorkspace& ws = workspaces.local();
            // The next edge's energy, when it is the reverse of this one and priced with it.
            bool have_next = false;
            NominalEnergy next;
            for (size_t e = r.begin(); e != r.end(); ++e) {
              if (nominal) {
                NominalEnergy q;
                if (have_next) {
                  q = std::move(next);
                  have_next = false;
                } else if (e + 1 != r.end() && reverseFollows(e)) {
                  std::array<NominalEnergy, 2> both = sim.nominalEnergyBothWays(
                      ws, configs.col(edges[e].from), configs.col(edges[e].to));
                  q = std::move(both[0]);
                  next = std::move(both[1]);
                  have_next = true;
                } else {
                  q = sim.nominalEnergy(ws, configs.col(edges[e].from), configs.col(edges[e].to));
                }
                if (take(e, q)) continue;
              }
              const EdgeResult res =
                  sim.simulate(ws, configs.col(edges[e].from), configs.col(edges[e].to));
              out.status[e] = res.status;
              out.energy[e] = res.energy;
              out.duration[e] = res.motion_duration;
              out.settle[e] = std::max(0.0, res.duration - res.motion_duration);
              out.peak_current[e] = res.peak_current;
              for (int j = 0; j < n; ++j)
                out.joint_energy[e * static_cast<size_t>(n) + static_cast<size_t>(j)] =
                    res.joint_energy[j];
            }
          });
    });
    if (progress) progress(end, edges.size());
  }
  return out;
}

}  // namespace armplan
