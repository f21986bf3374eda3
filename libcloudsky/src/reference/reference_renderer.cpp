// The CPU reference renderer (cloudsky_reference.h): the cloud model in double precision,
// with the same texels and the same filtering as the GPU, marched with fine uniform steps,
// exact empty-space skipping over cloudless weather cells, and no real-time shortcuts.
#include "../api/settings.h"
#include "../core/raw_enum.h"
#include "../frame_setup.h"
#include "../model/cloud_model.hpp"

#include <cloudsky/cloudsky_reference.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace csk::reference {
namespace {

namespace m = csk::model;
using glm::dvec2;
using glm::dvec3;
using glm::dvec4;

// UNORM8 quantisation, rounded to nearest as the generation passes do (csk_unorm8_bits).
uint8_t to_unorm8(double v) {
    return uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

int64_t wrap_index(int64_t i, int64_t n) {
    const int64_t r = i % n;
    return r < 0 ? r + n : r;
}

// An RGBA8 texture (2D or 3D, square/cubic, power-of-two not required) with the
// linear-filter, REPEAT sampling of Vulkan.
struct Texture {
    int64_t size = 0;
    int dimensions = 3;
    std::vector<uint8_t> texels; // RGBA per texel, x fastest

    dvec4 fetch(int64_t x, int64_t y, int64_t z) const {
        const size_t i = size_t(((z * size + y) * size + x) * 4);
        return dvec4(texels[i], texels[i + 1], texels[i + 2], texels[i + 3]) * (1.0 / 255.0);
    }

    dvec4 sample(dvec3 uvw) const {
        const dvec3 u = uvw * double(size) - dvec3(0.5);
        const dvec3 base = glm::floor(u);
        const dvec3 f = u - base;
        const int64_t x0 = wrap_index(int64_t(base.x), size), x1 = wrap_index(int64_t(base.x) + 1, size);
        const int64_t y0 = wrap_index(int64_t(base.y), size), y1 = wrap_index(int64_t(base.y) + 1, size);
        if (dimensions == 2) {
            return glm::mix(glm::mix(fetch(x0, y0, 0), fetch(x1, y0, 0), f.x),
                            glm::mix(fetch(x0, y1, 0), fetch(x1, y1, 0), f.x), f.y);
        }
        const int64_t z0 = wrap_index(int64_t(base.z), size), z1 = wrap_index(int64_t(base.z) + 1, size);
        const dvec4 c00 = glm::mix(fetch(x0, y0, z0), fetch(x1, y0, z0), f.x);
        const dvec4 c10 = glm::mix(fetch(x0, y1, z0), fetch(x1, y1, z0), f.x);
        const dvec4 c01 = glm::mix(fetch(x0, y0, z1), fetch(x1, y0, z1), f.x);
        const dvec4 c11 = glm::mix(fetch(x0, y1, z1), fetch(x1, y1, z1), f.x);
        return glm::mix(glm::mix(c00, c10, f.y), glm::mix(c01, c11, f.y), f.z);
    }
};

// A weather map and its empty cells: empty_cell[j * n + i] says the four texels a bilinear
// lookup in cell (i, j) reads all have zero coverage, so the density is zero in that cell.
struct WeatherTable {
    Texture map;
    std::vector<uint8_t> empty_cell;
    int64_t size() const { return map.size; }
};

// The noise volumes and default weather map of one seed, computed by the formulas the GPU
// generation passes run (csk_noise.glsl), texel centre by texel centre.
struct NoiseTables {
    uint32_t seed = 0;
    Texture base, detail;
    WeatherTable weather;
};

void find_empty_cells(WeatherTable* w) {
    const int64_t n = w->map.size;
    const auto& t = w->map.texels;
    w->empty_cell.resize(size_t(n * n));
    for (int64_t y = 0; y < n; ++y)
        for (int64_t x = 0; x < n; ++x) {
            const int64_t x1 = (x + 1) % n, y1 = (y + 1) % n;
            const bool empty = t[size_t((y * n + x) * 4)] == 0 && t[size_t((y * n + x1) * 4)] == 0 &&
                               t[size_t((y1 * n + x) * 4)] == 0 && t[size_t((y1 * n + x1) * 4)] == 0;
            w->empty_cell[size_t(y * n + x)] = empty ? 1 : 0;
        }
}

// A host's map (csk_reference_weather's or a layer's own), as the GPU samples it.
WeatherTable host_weather(uint32_t map_size, const uint8_t* texels) {
    WeatherTable w;
    w.map.size = map_size;
    w.map.dimensions = 2;
    w.map.texels.assign(texels, texels + size_t(map_size) * map_size * 4);
    find_empty_cells(&w);
    return w;
}

// The map each of the settings' layers reads (by number - 1).
using LayerMaps = std::array<const WeatherTable*, CSK_MAX_CLOUD_LAYERS>;

template <typename Fn> void parallel_for(int64_t count, uint32_t threads, Fn fn) {
    std::atomic<int64_t> next{0};
    auto worker = [&]() {
        for (int64_t i = next++; i < count; i = next++) fn(i);
    };
    std::vector<std::thread> pool;
    for (uint32_t t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
}

std::shared_ptr<const NoiseTables> build_tables(uint32_t seed, uint32_t threads) {
    auto tables = std::make_shared<NoiseTables>();
    tables->seed = seed;
    auto fill3d = [&](Texture& tex, int64_t n, auto texel_fn) {
        tex.size = n;
        tex.dimensions = 3;
        tex.texels.resize(size_t(n * n * n * 4));
        parallel_for(n * n, threads, [&](int64_t zy) {
            const int64_t z = zy / n, y = zy % n;
            for (int64_t x = 0; x < n; ++x) {
                const dvec4 v = texel_fn(dvec3((x + 0.5) / n, (y + 0.5) / n, (z + 0.5) / n));
                const size_t i = size_t(((z * n + y) * n + x) * 4);
                for (int c = 0; c < 4; ++c) tex.texels[i + size_t(c)] = to_unorm8(v[c]);
            }
        });
    };
    fill3d(tables->base, CSK_BASE_NOISE_SIZE, [&](dvec3 q) { return m::csk_base_noise_texel(q, seed); });
    fill3d(tables->detail, CSK_DETAIL_NOISE_SIZE, [&](dvec3 q) { return m::csk_detail_noise_texel(q, seed); });

    const int64_t n = CSK_WEATHER_SIZE;
    Texture& w = tables->weather.map;
    w.size = n;
    w.dimensions = 2;
    w.texels.resize(size_t(n * n * 4));
    parallel_for(n, threads, [&](int64_t y) {
        for (int64_t x = 0; x < n; ++x) {
            const dvec4 v = m::csk_weather_texel(dvec2((x + 0.5) / n, (y + 0.5) / n), seed);
            for (int c = 0; c < 4; ++c) w.texels[size_t((y * n + x) * 4 + c)] = to_unorm8(v[c]);
        }
    });
    find_empty_cells(&tables->weather);
    return tables;
}

// The tables are a few MiB and take seconds to build: keep the most recent seeds.
std::shared_ptr<const NoiseTables> tables_for(uint32_t seed, uint32_t threads) {
    static std::mutex mutex;
    static std::shared_ptr<const NoiseTables> cache[2];
    {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& t : cache)
            if (t && t->seed == seed) return t;
    }
    auto built = build_tables(seed, threads);
    std::lock_guard<std::mutex> lock(mutex);
    cache[1] = cache[0];
    cache[0] = built;
    return built;
}

// csk_reference_lighting's column incidence: off, the presets' (the column from the lit
// sample's own density, csk_profile_column, as the cloud pass), or the column marched at the
// light step (an exponent given: the model as tried in 0.5.3).
enum class ColumnIncidence { Off, Profile, Marched };

struct Renderer {
    const csk_settings& s;
    const FrameGeometry& g;
    const NoiseTables& tables;
    const LayerMaps& weather; // the seed's default, the host's, or a layer's own
    double step_m;
    double light_step_m;
    const csk::FrameLight& light;           // the sun and sky as the frame setup gives them to the GPU
    const csk::AtmosphereTables& atmosphere; // the sky's shared tables
    const csk::ViewSkyTables& sky;           // this frame's sky-view LUT and aerial volume
    dvec4 ambient_top, ambient_bottom;       // csk_ambient_radiance's levels (FrameUniforms)
    double ground_sky_over_pi;               // FrameUniforms atmosphere.w
    // csk_reference_lighting (its defaults filled in): the terms drawn, the models on trial,
    // and the sky's share of the ambient levels (the column's sky dimming).
    csk_reference_lighting lighting{};
    dvec4 ambient_sky_top{0.0}, ambient_sky_bottom{0.0};
    bool column_models = false; // the column marched (an up vector needed)
    ColumnIncidence column_incidence = ColumnIncidence::Profile;

    // The aerial perspective at `distance` along the ray through screen position uv, as
    // csk_sky_pass.glsl's aerial_at.
    dvec4 aerial_at(dvec2 uv, double distance) const {
        if (!light.aerial) return dvec4(0.0, 0.0, 0.0, 1.0);
        const double range = light.aerial_range;
        return m::csk_aerial_value(sky.aerial.trilinear_texture(m::csk_aerial_coords(uv, distance, range)), distance, range);
    }

    using Layer = csk::FrameGeometry::Layer;

    // Height fraction within `layer` of a point at relative altitude `rel_alt`.
    static double height_fraction(const Layer& layer, double rel_alt) {
        return (rel_alt - layer.delta_bottom) / (layer.delta_top - layer.delta_bottom);
    }
    // The layer a point at relative altitude `rel_alt` lies in (layers do not overlap), or
    // nullptr.
    const Layer* layer_at(double rel_alt) const {
        for (uint32_t k = 0; k < g.layer_count; ++k)
            if (rel_alt > g.layers[k].delta_bottom && rel_alt < g.layers[k].delta_top) return &g.layers[k];
        return nullptr;
    }

    // `coverage`, when given, gets the weather's coverage at p (0 outside the layer).
    double base_density(const Layer& layer, dvec3 p, double rel_alt, double h, double* coverage = nullptr,
                        double* type = nullptr) const {
        if (coverage) *coverage = 0.0;
        if (type) *type = 0.0;
        if (h <= 0.0 || h >= 1.0) return 0.0;
        const dvec4 w = weather_of(layer).map.sample(
            dvec3((dvec2(p.x, p.z) + layer.weather_offset) * g.weather_frequency, 0.0));
        const double c = w.x * layer.coverage;
        if (coverage) *coverage = c;
        if (c <= 0.0) return 0.0;
        const dvec4 b = tables.base.sample((dvec3(p.x, rel_alt, p.z) + g.base_offset) * g.base_frequency);
        const double cloud_type = layer.type < 0.0 ? w.z : layer.type;
        if (type) *type = cloud_type;
        return m::csk_base_density(b, c, cloud_type, h);
    }

    // The detailed density at p, and where asked its cheap density (`base`), coverage and
    // cloud type.
    double density(const Layer& layer, dvec3 p, double rel_alt, double h, double* coverage = nullptr,
                   double* base_out = nullptr, double* type = nullptr) const {
        const double base = base_density(layer, p, rel_alt, h, coverage, type);
        if (base_out) *base_out = base;
        if (base <= 0.0) return 0.0;
        const dvec4 d = tables.detail.sample((dvec3(p.x, rel_alt, p.z) + g.detail_offset) * g.detail_frequency);
        return m::csk_detailed_density(base, d, h, double(s.erosion));
    }

    const WeatherTable& weather_of(const Layer& layer) const { return *weather[layer.number - 1]; }

    // Weather-texel coordinates of camera-relative horizontal position (x, z) in `layer`.
    dvec2 weather_texel(const Layer& layer, double x, double z) const {
        return (dvec2(x, z) + layer.weather_offset) * (g.weather_frequency * double(weather_of(layer).size())) -
               dvec2(0.5);
    }

    // The density at camera-relative point p in whichever layer holds it (0 outside them all).
    double density_anywhere(dvec3 p) const {
        const double rel_alt = m::csk_relative_altitude(p, g.rh);
        const Layer* layer = layer_at(rel_alt);
        return layer ? density(*layer, p, rel_alt, height_fraction(*layer, rel_alt)) : 0.0;
    }

    // If the weather cell at ray distance t is cloudless, the distance where the ray leaves
    // it; otherwise t.
    double skip_empty(const Layer& layer, dvec3 dir, double t) const {
        const dvec2 wt = weather_texel(layer, dir.x * t, dir.z * t);
        const double ix = std::floor(wt.x), iz = std::floor(wt.y);
        const WeatherTable& weather = weather_of(layer);
        const int64_t n = weather.size();
        if (!weather.empty_cell[size_t(wrap_index(int64_t(iz), n) * n + wrap_index(int64_t(ix), n))]) return t;
        // Texels per metre along the ray, per axis. A component so small that the ray would
        // not leave the cell within any march distance counts as parallel to that boundary.
        const double scale = g.weather_frequency * double(n);
        const double rate_x = dir.x * scale, rate_z = dir.z * scale;
        double exit = 1e300;
        if (rate_x > 1e-12) exit = std::min(exit, t + (ix + 1.0 - wt.x) / rate_x);
        if (rate_x < -1e-12) exit = std::min(exit, t + (ix - wt.x) / rate_x);
        if (rate_z > 1e-12) exit = std::min(exit, t + (iz + 1.0 - wt.y) / rate_z);
        if (rate_z < -1e-12) exit = std::min(exit, t + (iz - wt.y) / rate_z);
        // Just across the boundary, and always forward: a ray exactly on a boundary would
        // otherwise find the same cell again and again.
        return std::max(exit + 1e-6, t + 1e-3);
    }

    // Optical depth of `layer` on the line from camera-relative point p along unit `dir`:
    // each of its crossings sampled in full at the light step (toward the sun: the cloud
    // shadow's truth and the other layers of a light march; up: a sample's column).
    double layer_optical_depth_along(const Layer& layer, dvec3 p, dvec3 dir) const {
        double optical_depth = 0.0;
        dvec2 crossings[2];
        const int count = m::csk_line_layer_segments(p, dir, g.rh, layer.delta_bottom, layer.delta_top,
                                                     crossings[0], crossings[1]);
        for (int k = 0; k < count; ++k) {
            const double length = crossings[k].y - crossings[k].x;
            const int steps = std::max(1, int(std::ceil(length / light_step_m)));
            const double ds = length / steps;
            for (int i = 0; i < steps; ++i) {
                const dvec3 q = p + dir * (crossings[k].x + (i + 0.5) * ds);
                const double q_alt = m::csk_relative_altitude(q, g.rh);
                optical_depth += density(layer, q, q_alt, height_fraction(layer, q_alt)) * ds;
            }
        }
        return double(s.absorption) * optical_depth;
    }
    // The same through every layer.
    double optical_depth_along(dvec3 p, dvec3 dir) const {
        double optical_depth = 0.0;
        for (uint32_t l = 0; l < g.layer_count; ++l) optical_depth += layer_optical_depth_along(g.layers[l], p, dir);
        return optical_depth;
    }

    // How much of the sky's light reaches p through the cloud around it: the mean over five
    // directions of the upper hemisphere (up, whose optical depth is `column`, and four 30
    // degrees above the horizon) of the diffuse transmission 1 / (1 + c tau) along each
    // (csk_reference_lighting's column_sky_dimming c). Under a deck every path is long; inside
    // a cumulus the sideways ones are short.
    double sky_openness(dvec3 p, dvec3 up, double column) const {
        const double c = double(lighting.column_sky_dimming);
        const dvec3 east = glm::normalize(glm::cross(std::fabs(up.x) < 0.9 ? dvec3(1.0, 0.0, 0.0) : dvec3(0.0, 0.0, 1.0), up));
        const dvec3 north = glm::cross(up, east);
        double sum = 1.0 / (1.0 + c * column);
        const double sin30 = 0.5, cos30 = 0.8660254037844386;
        for (const dvec3& side : {east, north, -east, -north}) {
            sum += 1.0 / (1.0 + c * optical_depth_along(p, glm::normalize(side * cos30 + up * sin30)));
        }
        return sum / 5.0;
    }

    // Optical depth toward the sun through every layer but `own` (0.5.1: a deck above shadows
    // the one below).
    double other_layers_optical_depth(const Layer& own, dvec3 p) const {
        double optical_depth = 0.0;
        for (uint32_t l = 0; l < g.layer_count; ++l)
            if (&g.layers[l] != &own) optical_depth += layer_optical_depth_along(g.layers[l], p, g.sun);
        return optical_depth;
    }

    // The thin high layer's optical depth on the line from p toward the sun (0.5.1), as
    // csk_cloud_fields.glsl's cirrus_optical_depth_toward.
    double cirrus_optical_depth(dvec3 p) const {
        if (g.cirrus_coverage <= 0.0) return 0.0;
        double s0 = 0.0, s1 = 0.0;
        if (!m::csk_line_sphere_crossings(p, g.sun, g.rh, g.cirrus_delta, s0, s1) || s1 <= 0.0) return 0.0;
        const dvec3 q = p + g.sun * (s0 > 0.0 ? s0 : s1);
        const double opacity = m::csk_cirrus_opacity(
            tables.base.sample(m::csk_cirrus_uvw(q.x, q.z, g.base_offset, g.base_frequency)), g.cirrus_coverage);
        return -std::log(1.0 - opacity);
    }

    // Optical depth toward the sun as clouds.comp's light_optical_depth gives it: x within
    // `layer`, y beyond it (the planet's shadow, the other layers and the thin high layer).
    dvec2 light_optical_depth(const Layer& layer, dvec3 p, double rel_alt) const {
        const double mu = glm::dot(m::csk_local_up(p, g.rh), g.sun);
        double t0 = 0.0, t1 = 0.0;
        if (mu < 0.0 && m::csk_sphere_crossings(mu, g.rh + rel_alt, g.delta_ground - rel_alt, t0, t1) && t0 > 0.0)
            return dvec2(0.0, 1e20);
        const double distance = s.light_distance_m;
        const int steps = std::max(1, int(std::ceil(distance / light_step_m)));
        const double ds = distance / steps;
        double optical_depth = 0.0;
        for (int i = 0; i < steps; ++i) {
            const dvec3 q = p + g.sun * ((i + 0.5) * ds);
            const double q_alt = m::csk_relative_altitude(q, g.rh);
            const double h = height_fraction(layer, q_alt);
            if (h <= 0.0 || h >= 1.0) break; // the light ray left the layer
            optical_depth += density(layer, q, q_alt, h);
        }
        return dvec2(double(s.absorption) * optical_depth * ds,
                     (g.layer_count > 1 ? other_layers_optical_depth(layer, p) : 0.0) + cirrus_optical_depth(p));
    }

    // The sun's transmittance through the whole cloud shell from camera-relative point p
    // (csk_reference_sun_transmittance): every light step of the line through the layer.
    double sun_transmittance(dvec3 p) const {
        const double rel_alt = m::csk_relative_altitude(p, g.rh);
        const double mu = glm::dot(m::csk_local_up(p, g.rh), g.sun);
        double t0 = 0.0, t1 = 0.0;
        if (mu < 0.0 && m::csk_sphere_crossings(mu, g.rh + rel_alt, g.delta_ground - rel_alt, t0, t1) && t0 > 0.0)
            return 0.0;
        return std::exp(-optical_depth_along(p, g.sun) - cirrus_optical_depth(p));
    }

    void pixel(uint32_t x, uint32_t y, uint32_t width, uint32_t height, float* color, float* cloud) const {
        const dvec4 ndc((x + 0.5) / width * 2.0 - 1.0, (y + 0.5) / height * 2.0 - 1.0, 0.5, 1.0);
        const dvec4 on_ray = g.world_from_clip * ndc;
        const dvec3 dir = glm::normalize(dvec3(on_ray) / on_ray.w);
        const double max_distance = s.max_distance_m;
        const double t_ground = m::csk_ground_distance(dir.y, g.rh, g.delta_ground);
        const double t_end = t_ground >= 0.0 ? std::min(t_ground, max_distance) : max_distance;
        const dvec2 screen_uv((x + 0.5) / width, (y + 0.5) / height);
        const double sun_radiance = s.sun_intensity;
        dvec3 background;
        if (t_ground >= 0.0) {
            const dvec3 ground = m::csk_ground_lit(g.sun, light.sky.sun_at_ground, ground_sky_over_pi);
            background = m::csk_apply_aerial(ground, 1.0, aerial_at(screen_uv, t_ground), sun_radiance);
        } else {
            const double r = light.camera_radius;
            const double horizon = m::csk_horizon_from_nadir(r);
            background = dvec3(sky.sky_view.bilinear(m::csk_sky_view_coords(dir, g.sun, horizon))) * sun_radiance;
            if (m::csk_sees_sun_disc(dir, g.sun, r))
                background += atmosphere.transmittance_at(r, dir.y) * (20.0 * sun_radiance);
        }
        dvec3 radiance(0.0);
        double transmittance = 1.0;
        double depth_sum = 0.0; // the opacity-weighted distance, as clouds.comp's
        if (g.layer_count > 0 || g.cirrus_coverage > 0.0) {
            // Every layer's stretches of the ray, nearest first; the thin high layer is a
            // stretch of no length without a layer (clouds.comp's cirrus_crossing).
            struct Stretch {
                dvec2 span;
                const Layer* layer;
            };
            Stretch stretches[2 * CSK_MAX_CLOUD_LAYERS + 1];
            int count = 0;
            for (uint32_t l = 0; l < g.layer_count; ++l) {
                dvec2 segments[2];
                const int n = m::csk_layer_segments(dir.y, g.rh, g.layers[l].delta_bottom, g.layers[l].delta_top,
                                                    t_end, segments[0], segments[1]);
                for (int k = 0; k < n; ++k) stretches[count++] = {segments[k], &g.layers[l]};
            }
            double near = 0.0, far = 0.0;
            if (g.cirrus_coverage > 0.0 && m::csk_sphere_crossings(dir.y, g.rh, g.cirrus_delta, near, far)) {
                const double t = near > 0.0 ? near : far;
                if (t > 0.0 && t < t_end) stretches[count++] = {dvec2(t, t), nullptr};
            }
            for (int i = 1; i < count; ++i) // insertion sort of a handful, as clouds.comp's
                for (int j = i; j > 0 && stretches[j].span.x < stretches[j - 1].span.x; --j)
                    std::swap(stretches[j], stretches[j - 1]);
            const double cos_sun = glm::dot(dir, g.sun);
            const dvec4 octaves(s.octave_attenuation, s.octave_extinction, s.octave_eccentricity,
                                double(s.scattering_octaves));
            for (int k = 0; k < count && transmittance > 1e-7; ++k) {
                if (!stretches[k].layer) { // the thin high layer
                    const double t = stretches[k].span.x;
                    const dvec3 p = dir * t;
                    const double opacity = m::csk_cirrus_opacity(
                        tables.base.sample(m::csk_cirrus_uvw(p.x, p.z, g.base_offset, g.base_frequency)),
                        g.cirrus_coverage);
                    if (opacity <= 0.0) continue;
                    const bool sun_term = (lighting.terms & CSK_REFERENCE_TERM_SUN) != 0;
                    const bool ambient_term = (lighting.terms & CSK_REFERENCE_TERM_AMBIENT) != 0;
                    const dvec3 source = m::csk_cirrus_source(
                        cos_sun, sun_term ? light.sky.sun_at_layer : dvec3(0.0),
                        ambient_term ? ambient_top : dvec4(0.0, 0.0, 0.0, ambient_top.w),
                        ambient_term ? ambient_bottom : dvec4(0.0), ambient_term ? double(s.ambient) : 0.0);
                    radiance += transmittance * opacity * source;
                    depth_sum += transmittance * opacity * t;
                    transmittance *= 1.0 - opacity;
                    continue;
                }
                const Layer& layer = *stretches[k].layer;
                double t = stretches[k].span.x;
                const double stop = stretches[k].span.y;
                while (t < stop && transmittance > 1e-7) {
                    const double after_skip = skip_empty(layer, dir, t);
                    if (after_skip > t) {
                        t = after_skip;
                        continue;
                    }
                    const double dt = std::min(step_m, stop - t);
                    const dvec3 p = dir * (t + 0.5 * dt);
                    const double rel_alt = m::csk_relative_altitude(p, g.rh);
                    const double h = height_fraction(layer, rel_alt);
                    double coverage = 0.0, base = 0.0, type = 0.0;
                    const double rho = density(layer, p, rel_alt, h, &coverage, &base, &type);
                    if (rho > 0.0) {
                        const double extinction = double(s.absorption) * rho;
                        const double buildup =
                            m::csk_octave_buildup(transmittance, transmittance * std::exp(-extinction * dt), coverage);
                        // The lighting models of csk_reference_lighting use the optical depth
                        // straight up from p: through its own layer (the column incidence's)
                        // and through every layer (the sky's dimming).
                        const dvec3 up = column_models ? m::csk_local_up(p, g.rh) : dvec3(0.0);
                        double sun_scattering = 0.0;
                        if (lighting.terms & CSK_REFERENCE_TERM_SUN) {
                            const dvec2 toward_sun = light_optical_depth(layer, p, rel_alt);
                            // The light that scattered several times came into the layer through
                            // the nearer of its sunlit side and its top with the column incidence:
                            // the presets' column from the sample's own density (as the cloud
                            // pass), or the column marched (an exponent given).
                            dvec2 split;
                            if (column_incidence == ColumnIncidence::Off) {
                                split = m::csk_sun_octaves(toward_sun.x + toward_sun.y, cos_sun, double(s.phase_g), octaves);
                            } else {
                                const double column =
                                    column_incidence == ColumnIncidence::Profile
                                        ? double(s.absorption) * (layer.delta_top - layer.delta_bottom) *
                                              m::csk_profile_column(base, coverage, type, h, double(s.erosion))
                                        : layer_optical_depth_along(layer, p, up);
                                // The presets' exponent follows the coverage; one given is used as it is.
                                const double exponent = column_incidence == ColumnIncidence::Profile
                                                            ? m::csk_incidence_exponent(coverage)
                                                            : double(lighting.column_incidence);
                                split = m::csk_sun_octaves_column(toward_sun.x, toward_sun.y, column, cos_sun,
                                                                  double(s.phase_g), octaves, exponent);
                            }
                            sun_scattering = split.x + split.y * buildup;
                        }
                        dvec3 ambient_light(0.0);
                        if (lighting.terms & CSK_REFERENCE_TERM_AMBIENT) {
                            ambient_light = m::csk_ambient_radiance(rho, h, ambient_top, ambient_bottom, double(s.ambient));
                            if (lighting.column_sky_dimming > 0.0f && ambient_top.w != 0.0) {
                                // The sky's light comes down through the cloud around and above
                                // the sample, the ground's up through the cloud below it.
                                const dvec3 sky_part =
                                    m::csk_ambient_radiance(rho, h, ambient_sky_top, ambient_sky_bottom, double(s.ambient));
                                const double below = optical_depth_along(p, -up);
                                const double c = double(lighting.column_sky_dimming);
                                ambient_light = sky_part * sky_openness(p, up, optical_depth_along(p, up)) +
                                                (ambient_light - sky_part) * (1.0 / (1.0 + c * below));
                            }
                        }
                        const dvec3 source = m::csk_source_radiance(sun_scattering, light.sky.sun_at_layer, ambient_light);
                        const double before = transmittance;
                        m::csk_integrate_step(radiance, transmittance, extinction, source, dt, true);
                        depth_sum += (before - transmittance) * (t + 0.5 * dt);
                    }
                    t += dt;
                }
            }
        }
        const double opacity = 1.0 - transmittance;
        if (opacity > 0.0)
            radiance = m::csk_apply_aerial(radiance, opacity, aerial_at(screen_uv, depth_sum / opacity), sun_radiance);
        const dvec3 final_color = background * transmittance + radiance;
        const size_t i = (size_t(y) * width + x) * 4;
        for (int c = 0; c < 3; ++c) color[i + size_t(c)] = float(final_color[c]);
        color[i + 3] = 1.0f;
        if (cloud) {
            for (int c = 0; c < 3; ++c) cloud[i + size_t(c)] = float(radiance[c]);
            cloud[i + 3] = float(1.0 - transmittance);
        }
    }
};

thread_local std::string g_last_error;

csk_result fail(csk_result r, const std::string& message) {
    g_last_error = message;
    return r;
}

// What both entry points check and build before any work: the effective settings, the
// frame's geometry (the GPU path's checks too, so that both refuse exactly the same frames),
// the options with their defaults, and the weather to render.
struct Prepared {
    csk_settings settings;
    csk::FrameGeometry geometry;
    csk_reference_options options;
    const csk_reference_weather* host = nullptr;
    bool has_lighting = false;
    csk_reference_lighting lighting{}; // its defaults filled in (every term, the presets' models)
    ColumnIncidence column_incidence = ColumnIncidence::Profile;
    const csk_reference_layer_weather* layer_maps[CSK_MAX_CLOUD_LAYERS] = {}; // a layer's own map, by number - 1
};

// The tables the layers read: the seed's default weather, or the host's map, and for each
// layer with a csk_reference_layer_weather its own.
struct WeatherTables {
    std::vector<WeatherTable> host;
    LayerMaps of_layer{};
    WeatherTables(const Prepared& p, const NoiseTables& tables) {
        host.reserve(1 + CSK_MAX_CLOUD_LAYERS); // no reallocation: of_layer points into it
        const WeatherTable* shared = &tables.weather;
        if (p.host) {
            host.push_back(host_weather(p.host->map_size, p.host->texels));
            shared = &host.back();
        }
        for (uint32_t k = 0; k < CSK_MAX_CLOUD_LAYERS; ++k) {
            of_layer[k] = shared;
            if (p.layer_maps[k]) {
                host.push_back(host_weather(p.host->map_size, p.layer_maps[k]->texels));
                of_layer[k] = &host.back();
            }
        }
    }
};

csk_result prepare(const csk_settings* settings, const csk_frame* frame, uint32_t width, uint32_t height,
                   const csk_reference_options* options, Prepared* out) {
    csk_reference_options& o = out->options;
    o = csk_reference_options{};
    if (options) o = *options;
    // The chain: at most one csk_reference_weather (its own next: layer maps only) and at most
    // one csk_reference_lighting (0.5.3), in either order.
    for (const void* link = o.next; link;) {
        const auto type = csk::raw_enum(static_cast<const csk_chain_header*>(link)->type);
        if (type == CSK_STRUCTURE_TYPE_REFERENCE_LIGHTING) {
            if (out->has_lighting)
                return fail(CSK_ERROR_INVALID_ARGUMENT, "options->next holds two csk_reference_lighting structs");
            const auto* lighting = static_cast<const csk_reference_lighting*>(link);
            out->has_lighting = true;
            out->lighting = *lighting;
            link = lighting->next;
            continue;
        }
        if (type != CSK_STRUCTURE_TYPE_REFERENCE_WEATHER || out->host)
            return fail(CSK_ERROR_INVALID_ARGUMENT,
                        "options->next must be NULL or a chain of one csk_reference_weather (its next NULL or "
                        "csk_reference_layer_weather structs) and one csk_reference_lighting; it holds " +
                            std::string(out->host ? "a second struct after the csk_reference_weather"
                                                  : "a struct of type " + std::to_string(type)));
        const auto* host = static_cast<const csk_reference_weather*>(link);
        link = nullptr; // the weather's next holds its layer maps
        for (const void* layer_link = host->next; layer_link;
             layer_link = static_cast<const csk_chain_header*>(layer_link)->next) {
            const auto* layer = static_cast<const csk_reference_layer_weather*>(layer_link);
            if (csk::raw_enum(layer->type) != CSK_STRUCTURE_TYPE_REFERENCE_LAYER_WEATHER)
                return fail(CSK_ERROR_INVALID_ARGUMENT, "csk_reference_weather.next holds a struct of type " +
                                                            std::to_string(csk::raw_enum(layer->type)) +
                                                            "; only csk_reference_layer_weather structs extend it");
            if (layer->layer < 1 || layer->layer > CSK_MAX_CLOUD_LAYERS)
                return fail(CSK_ERROR_OUT_OF_RANGE, "csk_reference_layer_weather.layer is " +
                                                        std::to_string(layer->layer) + "; layers are 1..4");
            if (out->layer_maps[layer->layer - 1])
                return fail(CSK_ERROR_INVALID_ARGUMENT,
                            "two csk_reference_layer_weather structs name layer " + std::to_string(layer->layer));
            if (!layer->texels)
                return fail(CSK_ERROR_INVALID_ARGUMENT, "csk_reference_layer_weather.texels of layer " +
                                                            std::to_string(layer->layer) + " is NULL");
            out->layer_maps[layer->layer - 1] = layer;
        }
        const uint32_t n = host->map_size;
        if (n < 256 || n > 4096 || (n & (n - 1)) != 0)
            return fail(CSK_ERROR_OUT_OF_RANGE, "csk_reference_weather.map_size must be 256, 512, 1024, 2048 or 4096");
        if (!host->texels) return fail(CSK_ERROR_INVALID_ARGUMENT, "csk_reference_weather.texels is NULL");
        if (!(host->drift >= 0.0f && host->drift <= 4.0f))
            return fail(CSK_ERROR_OUT_OF_RANGE, "csk_reference_weather.drift must be in 0..4");
        out->host = host;
    }
    csk_reference_lighting& lighting = out->lighting;
    const uint32_t all_terms = CSK_REFERENCE_TERM_SUN | CSK_REFERENCE_TERM_AMBIENT;
    if (lighting.terms & ~all_terms)
        return fail(CSK_ERROR_INVALID_ARGUMENT, "csk_reference_lighting.terms has bits " +
                                                    std::to_string(lighting.terms & ~all_terms) +
                                                    " that are not csk_reference_term_bits");
    if (lighting.terms == 0) lighting.terms = all_terms;
    if (lighting.column_incidence == CSK_REFERENCE_COLUMN_INCIDENCE_OFF) {
        out->column_incidence = ColumnIncidence::Off;
    } else if (!(lighting.column_incidence >= 0.0f && lighting.column_incidence <= 4.0f)) {
        return fail(CSK_ERROR_OUT_OF_RANGE,
                    "csk_reference_lighting.column_incidence must be in 0..4 or CSK_REFERENCE_COLUMN_INCIDENCE_OFF");
    } else if (lighting.column_incidence == 0.0f) { // the cloud pass's (its exponent by the coverage)
        out->column_incidence = ColumnIncidence::Profile;
    } else {
        out->column_incidence = ColumnIncidence::Marched;
    }
    if (!(lighting.column_sky_dimming >= 0.0f && lighting.column_sky_dimming <= 10.0f))
        return fail(CSK_ERROR_OUT_OF_RANGE, "csk_reference_lighting.column_sky_dimming must be in 0..10");
    if (o.step_m == 0.0f) o.step_m = 8.0f;
    if (o.light_step_m == 0.0f) o.light_step_m = 12.0f;
    if (!(o.step_m >= 0.05f && o.step_m <= 100.0f) || !(o.light_step_m >= 0.05f && o.light_step_m <= 100.0f))
        return fail(CSK_ERROR_OUT_OF_RANGE, "options step_m and light_step_m must be in 0.05..100 m");
    if (o.threads == 0) o.threads = std::max(1u, std::thread::hardware_concurrency());
    o.threads = std::min(o.threads, 256u);

    csk::Problem problem;
    csk_result r = csk::validate_settings(settings, &out->settings, &problem);
    if (r != CSK_SUCCESS) return fail(r, problem.message);
    csk::FrameSetup gpu_setup;
    r = csk::setup_frame(*frame, out->settings, width, height, &gpu_setup, &problem);
    if (r != CSK_SUCCESS) return fail(r, problem.message);
    r = csk::compute_frame_geometry(*frame, out->settings, &out->geometry, &problem,
                                    out->host ? double(out->host->drift) : 0.0);
    if (r != CSK_SUCCESS) return fail(r, problem.message);
    return CSK_SUCCESS;
}

} // namespace
} // namespace csk::reference

extern "C" {

CSK_API csk_result csk_reference_render(const csk_settings* settings, const csk_frame* frame, uint32_t width,
                                        uint32_t height, const csk_reference_options* options, float* out_color,
                                        float* out_cloud) {
    using namespace csk::reference;
    g_last_error.clear();
    if (!settings || !frame || !out_color)
        return fail(CSK_ERROR_INVALID_ARGUMENT, "settings, frame and out_color must not be NULL");
    if (width == 0 || height == 0 || width > 16384 || height > 16384)
        return fail(CSK_ERROR_SIZE_MISMATCH, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                                                 " is outside 1..16384 per side");
    Prepared p;
    const csk_result r = prepare(settings, frame, width, height, options, &p);
    if (r != CSK_SUCCESS) return r;
    const auto tables = tables_for(p.settings.seed, p.options.threads);
    const WeatherTables weather(p, *tables);
    const csk::FrameLight light = csk::frame_light(p.geometry, p.settings);
    csk::ViewSkyTables sky;
    csk::build_view_sky_tables(light.camera_radius, p.geometry.sun, p.geometry.world_from_clip, light.aerial_range, &sky);
    const dvec4 ambient_top(light.top, light.sky_model ? 1.0 : 0.0), ambient_bottom(light.bottom, 0.0);
    const dvec3 ground_sky = light.sky.sky_irradiance_ground / m::CSK_ATMO_PI;
    dvec3 sky_top(0.0), sky_bottom(0.0); // the ambient levels without the ground's light
    if (light.sky_model)
        m::csk_ambient_levels(light.sky.sky_irradiance_layer, dvec3(0.0), double(p.settings.ground_albedo),
                              double(p.settings.ambient), sky_top, sky_bottom);
    const Renderer renderer{p.settings, p.geometry, *tables, weather.of_layer,
                            double(p.options.step_m), double(p.options.light_step_m), light, csk::atmosphere_tables(),
                            sky, ambient_top, ambient_bottom, (ground_sky.x + ground_sky.y + ground_sky.z) / 3.0,
                            p.lighting, dvec4(sky_top, 1.0), dvec4(sky_bottom, 0.0),
                            p.column_incidence == ColumnIncidence::Marched || p.lighting.column_sky_dimming > 0.0f,
                            p.column_incidence};
    parallel_for(int64_t(height), p.options.threads, [&](int64_t y) {
        for (uint32_t x = 0; x < width; ++x) renderer.pixel(x, uint32_t(y), width, height, out_color, out_cloud);
    });
    return CSK_SUCCESS;
}

} // extern "C"

namespace csk::reference {
namespace {

// What csk_reference_sample_density and csk_reference_sun_transmittance share: the checks,
// then `value(renderer, camera-relative point)` at every point, in parallel.
template <typename Value>
csk_result evaluate_points(const csk_settings* settings, const csk_frame* frame, const csk_reference_options* options,
                           uint64_t count, const double* points, float* out, Value value) {
    g_last_error.clear();
    if (!settings || !frame || (count > 0 && (!points || !out)))
        return fail(CSK_ERROR_INVALID_ARGUMENT, "settings, frame, points and the output must not be NULL");
    if (count > (uint64_t(1) << 32))
        return fail(CSK_ERROR_SIZE_MISMATCH, "count " + std::to_string(count) + " is above 2^32 points");
    for (uint64_t i = 0; i < 3 * count; ++i)
        if (!std::isfinite(points[i]))
            return fail(CSK_ERROR_OUT_OF_RANGE, "point " + std::to_string(i / 3) + " is not finite");
    Prepared p;
    // The frame's image size does not matter here; 1x1 passes the frame checks.
    const csk_result r = prepare(settings, frame, 1, 1, options, &p);
    if (r != CSK_SUCCESS) return r;
    const auto tables = tables_for(p.settings.seed, p.options.threads);
    const WeatherTables weather(p, *tables);
    // The cloud field only: no light, no sky.
    const csk::FrameLight light{};
    const csk::ViewSkyTables sky{};
    const Renderer renderer{p.settings, p.geometry, *tables, weather.of_layer,
                            double(p.options.step_m), double(p.options.light_step_m), light, csk::atmosphere_tables(),
                            sky, dvec4(0.0), dvec4(0.0), 0.0, p.lighting, dvec4(0.0), dvec4(0.0), false};
    const dvec3 camera(frame->camera_position[0], frame->camera_position[1], frame->camera_position[2]);
    const int64_t chunk = 256;
    parallel_for((int64_t(count) + chunk - 1) / chunk, p.options.threads, [&](int64_t c) {
        const uint64_t end = std::min<uint64_t>(count, uint64_t(c + 1) * chunk);
        for (uint64_t i = uint64_t(c) * chunk; i < end; ++i) {
            // Camera-relative, as the renderer works; the subtraction is exact enough in
            // double for any world position.
            const dvec3 q = dvec3(points[3 * i], points[3 * i + 1], points[3 * i + 2]) - camera;
            out[i] = float(value(renderer, q));
        }
    });
    return CSK_SUCCESS;
}

} // namespace
} // namespace csk::reference

extern "C" {

CSK_API csk_result csk_reference_sample_density(const csk_settings* settings, const csk_frame* frame,
                                                const csk_reference_options* options, uint64_t count,
                                                const double* points, float* out_density) {
    return csk::reference::evaluate_points(settings, frame, options, count, points, out_density,
                                           [](const csk::reference::Renderer& renderer, csk::reference::dvec3 q) {
                                               return renderer.density_anywhere(q);
                                           });
}

CSK_API csk_result csk_reference_sun_transmittance(const csk_settings* settings, const csk_frame* frame,
                                                   const csk_reference_options* options, uint64_t count,
                                                   const double* points, float* out_transmittance) {
    return csk::reference::evaluate_points(settings, frame, options, count, points, out_transmittance,
                                           [](const csk::reference::Renderer& renderer, csk::reference::dvec3 q) {
                                               return renderer.sun_transmittance(q);
                                           });
}

CSK_API const char* csk_reference_last_error(void) {
    return csk::reference::g_last_error.c_str();
}

} // extern "C"
