// The march's cost model: what a GPU's time follows, computed from the cost diagnostic
// (CSK_DEBUG_OUTPUT_MARCH_COST) of any device, lavapipe included (docs/cost-model.md).
//
// The diagnostic gives every invocation of the march dispatch, in dispatch order, its
// dependent texture-read rounds: the chain of latencies it waits through. A GPU runs 32
// invocations in lockstep (a warp), so a warp takes as long as its slowest lane; a
// workgroup (two warps) holds its place on a multiprocessor until both are done, and
// workgroups start in dispatch order as places free up.
#pragma once

#include <cstdint>
#include <vector>

namespace bench {

// The GPU the makespan is scheduled on: how many workgroups can be resident at once.
struct CostDevice {
    uint32_t multiprocessors = 132;    // NVIDIA H100 SXM and H200
    uint32_t groups_per_multiprocessor = 8;
};

struct MarchCost {
    uint64_t invocations = 0;      // launched (the diagnostic's A)
    uint64_t warps = 0;            // 32-invocation groups, in dispatch order
    double lane_rounds = 0.0;      // sum over invocations: the total work, in read rounds
    double warp_iterations = 0.0;  // sum over warps of the slowest lane's rounds
    double critical_path = 0.0;    // the slowest warp's rounds
    double steps = 0.0, fetches = 0.0; // sums over invocations
    double lane_efficiency = 0.0;  // lane_rounds / (32 warp_iterations): 1 when no lane waits for another
    // Per device model (the same order as the devices asked for):
    std::vector<double> waves;     // workgroups / resident workgroups
    std::vector<double> makespan;  // rounds until the last workgroup ends, list-scheduled in dispatch order
};

// From the diagnostic image (RGBA floats, width x height texels: R steps, G rounds, B
// fetches, A launched), for each device model.
MarchCost march_cost(const std::vector<float>& diagnostic, const std::vector<CostDevice>& devices);

} // namespace bench
