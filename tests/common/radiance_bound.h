// The largest cloud radiance per unit of opacity the model allows for the effective
// settings `s` and a sun at elevation sine `sun_y`: every octave at its phase function's
// peak, unshadowed, the sun unattenuated by the atmosphere, and the brightest ambient
// (csk_source_bound), since the analytic or rectangle-rule accumulation never exceeds the
// largest source S times the opacity; plus, with aerial perspective, the haze in front of
// the cloud, which never exceeds the brightest sky seen from the camera (the in-scatter over
// a part of a ray is below that over all of it). Uses the library's own CPU formulas
// (header-only model, and the sky's tables from cloudsky_model_cpu).
#pragma once

#include "model/atmosphere.h"
#include "model/cloud_model.hpp"

#include <cloudsky/cloudsky.h>

#include <algorithm>

namespace test {

inline double radiance_bound_per_opacity(const csk_settings& s, double sun_y, double layer_altitude,
                                         double camera_altitude = 0.0) {
    namespace m = csk::model;
    const m::vec4 octaves(s.octave_attenuation, s.octave_extinction, s.octave_eccentricity, s.scattering_octaves);
    m::vec4 top(0.0), bottom(0.0);
    if (s.ambient_model == CSK_AMBIENT_MODEL_SKY) {
        const double c = std::sqrt(std::max(1.0 - sun_y * sun_y, 0.0));
        const csk::SkyLight light = csk::sky_light(glm::dvec3(c, sun_y, 0.0), s.sun_intensity, layer_altitude);
        m::vec3 t, b;
        m::csk_ambient_levels(light.sky_irradiance_layer,
                              light.sun_at_ground * std::max(sun_y, 0.0) + light.sky_irradiance_ground,
                              s.ground_albedo, s.ambient, t, b);
        top = m::vec4(t, 1.0);
        bottom = m::vec4(b, 0.0);
    }
    double bound = 0.0;
    for (double cos_theta : {-1.0, 1.0}) { // the peaks: forward for g > 0, backward for g < 0
        const m::vec3 v = m::csk_source_bound(cos_theta, s.phase_g, octaves, m::vec3(s.sun_intensity), top, bottom,
                                              s.ambient);
        bound = std::max({bound, v.x, v.y, v.z});
        if (s.cirrus_coverage > 0.0f) { // the thin high layer's ice phase
            const m::vec3 c = m::csk_cirrus_source(cos_theta, m::vec3(s.sun_intensity), top, bottom, s.ambient);
            bound = std::max({bound, c.x, c.y, c.z});
        }
    }
    if (s.aerial_perspective == CSK_TOGGLE_ON) {
        const double c = std::sqrt(std::max(1.0 - sun_y * sun_y, 0.0));
        csk::ViewSkyTables sky;
        csk::build_view_sky_tables(m::csk_atmo_camera_radius(camera_altitude), glm::dvec3(c, sun_y, 0.0),
                                   glm::dmat4(1.0), 1000.0, &sky);
        double brightest = 0.0;
        for (const auto& t : sky.sky_view.texels) brightest = std::max({brightest, t.x, t.y, t.z});
        bound += brightest * s.sun_intensity;
    }
    return bound;
}

} // namespace test
