// cloudsky-sky-environment: the world's light besides the sun as a lat-long environment map
// for bench/truth/truth.py (Mitsuba 3's `envmap`, row 0 toward +Y): the sky cloudsky draws
// (csk_atmosphere.glsl, marched per direction) seen from `altitude`, and below the horizon a
// diffuse ground of `ground_albedo` lit by the sun and that sky, as the ambient model sky
// assumes (no cloud shadows). Raw little-endian float32 RGB rows, `height` x 2 `height`.
//   cloudsky-sky-environment SUN_AZIMUTH_DEG SUN_ELEVATION_DEG ALTITUDE_M GROUND_ALBEDO SUN_RADIANCE HEIGHT OUT.f32
// Directions as Mitsuba's envmap maps them: u = azimuth / 2 pi from -Z toward +X (cloudsky's
// yaw convention), v = zenith angle / pi.
#include "model/atmosphere.h"
#include "model/cloud_model.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 8) {
        std::fprintf(stderr, "usage: cloudsky-sky-environment SUN_AZIMUTH_DEG SUN_ELEVATION_DEG ALTITUDE_M "
                             "GROUND_ALBEDO SUN_RADIANCE HEIGHT OUT.f32\n");
        return 2;
    }
    const double a = std::atof(argv[1]) * M_PI / 180.0, e = std::atof(argv[2]) * M_PI / 180.0;
    const double altitude = std::atof(argv[3]), albedo = std::atof(argv[4]), sun_radiance = std::atof(argv[5]);
    const int height = std::atoi(argv[6]), width = 2 * height;
    if (height < 4 || height > 4096) return 2;
    const glm::dvec3 sun(std::cos(e) * std::sin(a), std::sin(e), -std::cos(e) * std::cos(a));
    const csk::SkyLight light = csk::sky_light(sun, sun_radiance, altitude);
    const glm::dvec3 ground = albedo * (light.sun_at_ground * std::max(sun.y, 0.0) + light.sky_irradiance_ground) / M_PI;
    std::vector<float> rgb(size_t(width) * height * 3);
    for (int y = 0; y < height; ++y) {
        const double theta = (y + 0.5) / height * M_PI;
        for (int x = 0; x < width; ++x) {
            const double phi = (x + 0.5) / width * 2.0 * M_PI;
            const glm::dvec3 dir(std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi));
            const glm::dvec3 v = dir.y > 0.0 ? csk::march_sky(altitude, dir, sun, 60) * sun_radiance : ground;
            for (int c = 0; c < 3; ++c) rgb[(size_t(y) * width + x) * 3 + size_t(c)] = float(v[c]);
        }
    }
    FILE* f = std::fopen(argv[7], "wb");
    if (!f || std::fwrite(rgb.data(), sizeof(float), rgb.size(), f) != rgb.size()) return 1;
    std::fclose(f);
    // The sun's radiance at the layer, as the frame setup gives it to the clouds (sun_color):
    // the truth's directional emitter carries the same.
    const csk::SkyLight at_layer = csk::sky_light(sun, sun_radiance, altitude);
    std::printf("sun_at_layer %.9g %.9g %.9g\n", at_layer.sun_at_layer.x, at_layer.sun_at_layer.y, at_layer.sun_at_layer.z);
    return 0;
}
