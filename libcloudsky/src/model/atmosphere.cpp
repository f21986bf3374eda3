#include "atmosphere.h"

#include "cloud_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>

namespace csk {

glm::dvec4 Table::bilinear(glm::dvec2 uv) const {
    const double fx = std::clamp(uv.x, 0.0, 1.0) * (width - 1), fy = std::clamp(uv.y, 0.0, 1.0) * (height - 1);
    const int x0 = std::min(int(fx), width - 1), y0 = std::min(int(fy), height - 1);
    const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
    const double tx = fx - x0, ty = fy - y0;
    return glm::mix(glm::mix(at(x0, y0, 0), at(x1, y0, 0), tx), glm::mix(at(x0, y1, 0), at(x1, y1, 0), tx), ty);
}

glm::dvec4 Table::trilinear_texture(glm::dvec3 uvw) const {
    auto axis = [](double u, int n, int* i0, int* i1, double* t) {
        const double f = std::clamp(u * n - 0.5, 0.0, double(n - 1));
        *i0 = std::min(int(f), n - 1);
        *i1 = std::min(*i0 + 1, n - 1);
        *t = f - *i0;
    };
    int x0, x1, y0, y1, z0, z1;
    double tx, ty, tz;
    axis(uvw.x, width, &x0, &x1, &tx);
    axis(uvw.y, height, &y0, &y1, &ty);
    axis(uvw.z, depth, &z0, &z1, &tz);
    const glm::dvec4 a = glm::mix(glm::mix(at(x0, y0, z0), at(x1, y0, z0), tx), glm::mix(at(x0, y1, z0), at(x1, y1, z0), tx), ty);
    const glm::dvec4 b = glm::mix(glm::mix(at(x0, y0, z1), at(x1, y0, z1), tx), glm::mix(at(x0, y1, z1), at(x1, y1, z1), tx), ty);
    return glm::mix(a, b, tz);
}

glm::dvec3 AtmosphereTables::transmittance_at(double r, double mu) const {
    return glm::dvec3(transmittance.bilinear(model::csk_transmittance_uv(r, mu)));
}
glm::dvec3 AtmosphereTables::multiscattering_at(double r, double mu_sun) const {
    return glm::dvec3(multiscattering.bilinear(model::csk_multiscattering_uv(r, mu_sun)));
}

namespace model {
namespace {
// The marches read the process's tables (immutable once built); the brute-force variant
// below is a separate copy of them that integrates instead.
const AtmosphereTables* g_tables = nullptr;
dvec3 table_transmittance(double r, double mu) {
    return g_tables->transmittance_at(r, mu);
}
dvec3 table_multiscattering(double r, double mu_sun) {
    return g_tables->multiscattering_at(r, mu_sun);
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#define CSK_SAMPLE_TRANSMITTANCE(r, mu) table_transmittance(r, mu)
#define CSK_SAMPLE_MULTISCATTERING(r, mu_sun) table_multiscattering(r, mu_sun)
#define CSK_INOUT(T) T&
#include "csk_atmosphere_march.glsl"
#undef CSK_INOUT
#undef CSK_SAMPLE_TRANSMITTANCE
#undef CSK_SAMPLE_MULTISCATTERING
#pragma GCC diagnostic pop
} // namespace
} // namespace model

namespace brute {
namespace {
// A copy of the multiple-scattering texel that integrates the transmittance instead of
// reading its table.
using namespace glm;
using real = double;
using vec2 = dvec2;
using vec3 = dvec3;
using vec4 = dvec4;
using namespace model;
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#undef CSK_ATMOSPHERE_MARCH_GLSL
#define CSK_SAMPLE_TRANSMITTANCE(r, mu) csk_transmittance_to_top(r, mu, 200)
#define CSK_SAMPLE_MULTISCATTERING(r, mu_sun) vec3(0.0)
#define CSK_INOUT(T) T&
#include "csk_atmosphere_march.glsl"
#undef CSK_INOUT
#undef CSK_SAMPLE_TRANSMITTANCE
#undef CSK_SAMPLE_MULTISCATTERING
#pragma GCC diagnostic pop
} // namespace
} // namespace brute

const AtmosphereTables& atmosphere_tables() {
    static AtmosphereTables tables;
    static std::once_flag once;
    std::call_once(once, [] {
        Table& t = tables.transmittance;
        t.width = int(CSK_TRANSMITTANCE_WIDTH);
        t.height = int(CSK_TRANSMITTANCE_HEIGHT);
        t.texels.resize(size_t(t.width) * t.height);
        for (int y = 0; y < t.height; ++y)
            for (int x = 0; x < t.width; ++x) {
                const glm::dvec2 rm = model::csk_transmittance_params(glm::dvec2(x, y) / glm::dvec2(t.width - 1, t.height - 1));
                t.texels[size_t(y * t.width + x)] =
                    glm::dvec4(model::csk_transmittance_to_top(rm.x, rm.y, int(CSK_TRANSMITTANCE_STEPS)), 1.0);
            }
        model::g_tables = &tables; // the multiple-scattering texels read the transmittance
        Table& m = tables.multiscattering;
        m.width = m.height = int(CSK_MULTISCATTERING_SIZE);
        m.texels.resize(size_t(m.width) * m.height);
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x < m.width; ++x) {
                const double ux = double(x) / (m.width - 1), uy = double(y) / (m.height - 1);
                const double r = std::clamp(model::CSK_ATMO_BOTTOM + uy * (model::CSK_ATMO_TOP - model::CSK_ATMO_BOTTOM),
                                            model::CSK_ATMO_BOTTOM + 1.0, model::CSK_ATMO_TOP - 1.0);
                m.texels[size_t(y * m.width + x)] =
                    glm::dvec4(model::csk_multiscattering_texel(r, ux * 2.0 - 1.0, int(CSK_MULTISCATTERING_STEPS)), 1.0);
            }
    });
    return tables;
}

void build_view_sky_tables(double r, glm::dvec3 sun, const glm::dmat4& world_from_clip, double range,
                           ViewSkyTables* out) {
    atmosphere_tables();
    Table& s = out->sky_view;
    s.width = int(CSK_SKY_VIEW_WIDTH);
    s.height = int(CSK_SKY_VIEW_HEIGHT);
    s.texels.resize(size_t(s.width) * s.height);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            s.texels[size_t(y * s.width + x)] = glm::dvec4(
                model::csk_sky_view_texel(r, sun, glm::dvec2(x, y) / glm::dvec2(s.width - 1, s.height - 1)), 1.0);
    Table& a = out->aerial;
    a.width = a.height = a.depth = int(CSK_AERIAL_SIZE);
    a.texels.resize(size_t(a.width) * a.height * a.depth);
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            const glm::dvec2 ndc = (glm::dvec2(x, y) + 0.5) / double(CSK_AERIAL_SIZE) * 2.0 - 1.0;
            const glm::dvec4 on_ray = world_from_clip * glm::dvec4(ndc, 0.5, 1.0);
            const glm::dvec3 dir = glm::normalize(glm::dvec3(on_ray) / on_ray.w);
            glm::dvec3 radiance(0.0), throughput(1.0);
            for (int k = 0; k < a.depth; ++k)
                a.texels[size_t((k * a.height + y) * a.width + x)] =
                    model::csk_aerial_slice(r, dir, sun, uint32_t(k), range, radiance, throughput);
        }
}

namespace {

// The irradiance of a horizontal surface under the sky per unit of sun radiance at radius r
// for a sun at elevation sine mu_sun: the cosine-weighted sky over the upper hemisphere, 8
// elevations (midpoint in the elevation sine) by 16 azimuths, each marched in 16 steps.
glm::dvec3 sky_irradiance(double r, double mu_sun) {
    const glm::dvec3 sun(std::sqrt(std::max(1.0 - mu_sun * mu_sun, 0.0)), mu_sun, 0.0);
    glm::dvec3 sum(0.0);
    const int ne = 8, na = 16;
    for (int i = 0; i < ne; ++i)
        for (int j = 0; j < na; ++j) {
            const double mu = (i + 0.5) / ne, phi = 2.0 * model::CSK_ATMO_PI * (j + 0.5) / na;
            const double s = std::sqrt(1.0 - mu * mu);
            const glm::dvec3 dir(s * std::cos(phi), mu, s * std::sin(phi));
            glm::dvec3 transmittance(1.0);
            sum += model::csk_sky_inscatter(r, dir, sun, 1e9, 16, transmittance) * mu;
        }
    // E = integral of L mu d omega = 2 pi * mean over (mu, phi) of L mu (d omega = d mu d phi).
    return sum * (2.0 * model::CSK_ATMO_PI / (ne * na));
}

// sky_irradiance at one radius, tabulated over the sun's elevation sine (65 values in
// -1..1, read linearly): a frame's lookup costs nothing, the table about 45 ms once per
// radius (the layer's altitude: a settings change), kept for the last few radii.
struct IrradianceTable {
    double r = -1.0;
    glm::dvec3 values[65];
};

glm::dvec3 tabulated_irradiance(double r, double mu_sun) {
    static std::mutex mutex;
    static IrradianceTable tables[4];
    static uint32_t next = 0;
    std::lock_guard<std::mutex> lock(mutex);
    IrradianceTable* table = nullptr;
    for (IrradianceTable& t : tables)
        if (t.r == r) table = &t;
    if (!table) {
        table = &tables[next];
        next = (next + 1) % 4;
        table->r = r;
        for (int k = 0; k < 65; ++k) table->values[k] = sky_irradiance(r, -1.0 + k / 32.0);
    }
    const double f = (std::clamp(mu_sun, -1.0, 1.0) + 1.0) * 32.0;
    const int k = std::min(int(f), 63);
    return glm::mix(table->values[k], table->values[k + 1], f - k);
}

} // namespace

SkyLight sky_light(glm::dvec3 sun, double sun_radiance, double layer_altitude) {
    atmosphere_tables();
    SkyLight light;
    const double r_layer = model::csk_atmo_camera_radius(layer_altitude);
    const double r_ground = model::CSK_ATMO_BOTTOM + 1.0;
    light.sun_at_layer = model::csk_sun_transmittance(r_layer, sun.y) * sun_radiance;
    light.sun_at_ground = sun.y > 0.0 ? model::csk_sun_transmittance(r_ground, sun.y) * sun_radiance : glm::dvec3(0.0);
    light.sky_irradiance_layer = tabulated_irradiance(r_layer, sun.y) * sun_radiance;
    light.sky_irradiance_ground = tabulated_irradiance(r_ground, sun.y) * sun_radiance;
    return light;
}

glm::dvec3 march_sky(double altitude, glm::dvec3 dir, glm::dvec3 sun, int steps) {
    atmosphere_tables();
    glm::dvec3 transmittance(1.0);
    return model::csk_sky_inscatter(model::csk_atmo_camera_radius(altitude), dir, sun, 1e9, steps, transmittance);
}

glm::dvec3 direct_multiscattering(double r, double mu_sun) {
    return brute::csk_multiscattering_texel(r, mu_sun, int(CSK_MULTISCATTERING_STEPS));
}

} // namespace csk
