// Error of a frame against its reference, and timing statistics.
#pragma once

#include <cstddef>
#include <vector>

namespace bench {

struct ImageError {
    double rel_rmse = 0.0;       // of the final linear RGB: ||a - b|| / ||b||
    double cloud_rel_rmse = 0.0; // of the premultiplied cloud radiance (0 when the reference has none)
    double opacity_max = 0.0;    // max |cloud.A - reference cloud.A|
    double opacity_mean = 0.0;
};

// RGBA float images of equal size.
ImageError compare_images(const std::vector<float>& color, const std::vector<float>& cloud,
                          const std::vector<float>& ref_color, const std::vector<float>& ref_cloud);

// Relative RMSE of the cloud radiance over the pixels where `mask` (one per pixel) is set;
// 0 when none is.
double masked_cloud_rel_rmse(const std::vector<float>& cloud, const std::vector<float>& ref_cloud,
                             const std::vector<bool>& mask);

double median(std::vector<double> values);
// Nearest-rank percentile, p in (0, 100].
double percentile(std::vector<double> values, double p);

} // namespace bench
