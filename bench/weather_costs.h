// cloudsky-bench --weather-costs (weather_costs.cpp).
#pragma once

#include "host/headless_vulkan.h"

#include <cstdint>
#include <string>

namespace bench {

// Measures the weather API's costs on `vulkan` at width x height and writes them to
// json_path. 0 on success.
int run_weather_costs(host::HeadlessVulkan& vulkan, uint32_t width, uint32_t height, uint32_t frames,
                      const std::string& json_path);

} // namespace bench
