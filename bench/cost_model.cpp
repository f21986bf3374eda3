#include "cost_model.h"

#include <algorithm>
#include <functional>
#include <queue>

namespace bench {

namespace {
constexpr size_t kWarp = 32, kGroup = 64; // NVIDIA's warp; cloudsky's 8x8 workgroups
}

MarchCost march_cost(const std::vector<float>& diagnostic, const std::vector<CostDevice>& devices) {
    MarchCost cost;
    const size_t texels = diagnostic.size() / 4;
    // The launched invocations are a prefix of the texels (the rest are 0).
    size_t launched = 0;
    for (size_t i = 0; i < texels; ++i)
        if (diagnostic[i * 4 + 3] > 0.5f) launched = i + 1;
    std::vector<double> group_rounds((launched + kGroup - 1) / kGroup, 0.0);
    for (size_t warp = 0; warp * kWarp < launched; ++warp) {
        double slowest = 0.0;
        for (size_t lane = warp * kWarp; lane < std::min(launched, (warp + 1) * kWarp); ++lane) {
            const float* t = &diagnostic[lane * 4];
            cost.invocations += t[3] > 0.5f ? 1 : 0;
            cost.steps += t[0];
            cost.lane_rounds += t[1];
            cost.fetches += t[2];
            slowest = std::max(slowest, double(t[1]));
        }
        cost.warps += 1;
        cost.warp_iterations += slowest;
        cost.critical_path = std::max(cost.critical_path, slowest);
        double& group = group_rounds[warp * kWarp / kGroup];
        group = std::max(group, slowest);
    }
    cost.lane_efficiency = cost.warp_iterations > 0.0 ? cost.lane_rounds / (double(kWarp) * cost.warp_iterations) : 1.0;
    for (const CostDevice& device : devices) {
        const size_t slots = size_t(device.multiprocessors) * device.groups_per_multiprocessor;
        cost.waves.push_back(double(group_rounds.size()) / double(slots));
        // Each workgroup takes the place that frees first; a min-heap of the places' end times.
        std::priority_queue<double, std::vector<double>, std::greater<double>> ends;
        double makespan = 0.0;
        for (double rounds : group_rounds) {
            double start = 0.0;
            if (ends.size() == slots) {
                start = ends.top();
                ends.pop();
            }
            ends.push(start + rounds);
            makespan = std::max(makespan, start + rounds);
        }
        cost.makespan.push_back(makespan);
    }
    return cost;
}

} // namespace bench
