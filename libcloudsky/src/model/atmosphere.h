// The sky's tables on the CPU (csk_atmosphere.glsl, in double): the transmittance and
// multiple-scattering LUTs, built once per process from the same formulas the atmosphere
// pass runs; the per-frame sky-view LUT and aerial-perspective volume of the CPU reference;
// and what the frame setup takes from the sky for the clouds' lighting.
#pragma once

#include <glm/glm.hpp>

#include <vector>

namespace csk {

// A table of RGBA texels, read bilinearly (or trilinearly) with clamping, uv 0 and 1 at the
// first and last texels' centres: as the GPU's linear sampler reads it at those coordinates.
struct Table {
    int width = 0, height = 0, depth = 1;
    std::vector<glm::dvec4> texels; // x fastest, then y, then z
    glm::dvec4 at(int x, int y, int z) const { return texels[size_t((z * height + y) * width + x)]; }
    glm::dvec4 bilinear(glm::dvec2 uv) const;
    // The volume read at texture coordinates uvw (texel centres at (i + 0.5) / n, clamped),
    // as a sampler3D's linear filter with clamp-to-edge.
    glm::dvec4 trilinear_texture(glm::dvec3 uvw) const;
};

struct AtmosphereTables {
    Table transmittance;   // CSK_TRANSMITTANCE_WIDTH x _HEIGHT
    Table multiscattering; // CSK_MULTISCATTERING_SIZE^2
    glm::dvec3 transmittance_at(double r, double mu) const;
    glm::dvec3 multiscattering_at(double r, double mu_sun) const;
};

// Built on first use (thread-safe), kept for the process.
const AtmosphereTables& atmosphere_tables();

// The sky-view LUT and aerial-perspective volume of one frame (the CPU reference's).
struct ViewSkyTables {
    Table sky_view; // CSK_SKY_VIEW_WIDTH x _HEIGHT
    Table aerial;   // CSK_AERIAL_SIZE^3
};
// For a camera at sky radius `r`, the sun `sun` (camera-local unit vector), the view's
// `world_from_clip` and the aerial range: the texels the atmosphere pass writes.
void build_view_sky_tables(double r, glm::dvec3 sun, const glm::dmat4& world_from_clip, double range,
                           ViewSkyTables* out);

// What the clouds take from the sky at a frame: the sun's radiance at the layer and at the
// ground, the sky's irradiance of a horizontal surface at the layer and at the ground (from a
// table over the sun's elevation per layer altitude, built on first use: about 45 ms once;
// then a lookup). Thread-safe.
struct SkyLight {
    glm::dvec3 sun_at_layer{0.0}, sun_at_ground{0.0};
    glm::dvec3 sky_irradiance_layer{0.0}, sky_irradiance_ground{0.0};
};
SkyLight sky_light(glm::dvec3 sun, double sun_radiance, double layer_altitude);

// The checks of the tables: the sky's radiance per unit of sun radiance along one exact
// direction, marched in `steps` steps from a camera `altitude` above the sky's ground (the
// sky-view LUT's texels take CSK_SKY_VIEW_STEPS); and Psi_ms integrated at (r, mu_sun)
// itself, the transmittance integrated too (the LUT interpolates between its texels).
glm::dvec3 march_sky(double altitude, glm::dvec3 dir, glm::dvec3 sun, int steps);
glm::dvec3 direct_multiscattering(double r, double mu_sun);

} // namespace csk
