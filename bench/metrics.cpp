#include "metrics.h"

#include <algorithm>
#include <cmath>

namespace bench {

ImageError compare_images(const std::vector<float>& color, const std::vector<float>& cloud,
                          const std::vector<float>& ref_color, const std::vector<float>& ref_cloud) {
    ImageError e;
    double num = 0.0, den = 0.0, cloud_num = 0.0, cloud_den = 0.0;
    const size_t pixels = color.size() / 4;
    for (size_t i = 0; i < pixels; ++i) {
        for (size_t c = 0; c < 3; ++c) {
            const double d = double(color[i * 4 + c]) - ref_color[i * 4 + c];
            num += d * d;
            den += double(ref_color[i * 4 + c]) * ref_color[i * 4 + c];
            const double dc = double(cloud[i * 4 + c]) - ref_cloud[i * 4 + c];
            cloud_num += dc * dc;
            cloud_den += double(ref_cloud[i * 4 + c]) * ref_cloud[i * 4 + c];
        }
        const double da = std::fabs(double(cloud[i * 4 + 3]) - ref_cloud[i * 4 + 3]);
        e.opacity_max = std::max(e.opacity_max, da);
        e.opacity_mean += da;
    }
    e.rel_rmse = den > 0.0 ? std::sqrt(num / den) : 0.0;
    e.cloud_rel_rmse = cloud_den > 0.0 ? std::sqrt(cloud_num / cloud_den) : 0.0;
    e.opacity_mean = pixels ? e.opacity_mean / double(pixels) : 0.0;
    return e;
}

double masked_cloud_rel_rmse(const std::vector<float>& cloud, const std::vector<float>& ref_cloud,
                             const std::vector<bool>& mask) {
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i]) continue;
        for (size_t c = 0; c < 3; ++c) {
            const double d = double(cloud[i * 4 + c]) - ref_cloud[i * 4 + c];
            num += d * d;
            den += double(ref_cloud[i * 4 + c]) * ref_cloud[i * 4 + c];
        }
    }
    return den > 0.0 ? std::sqrt(num / den) : 0.0;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t rank = size_t(std::ceil(p / 100.0 * double(v.size())));
    return v[std::min(v.size(), std::max<size_t>(rank, 1)) - 1];
}

} // namespace bench
