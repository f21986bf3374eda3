// The embedded default scene, generated: a 24 km square of terrain with a mountain 8 km
// north (-Z) of the origin whose summit (3000 m) stands in the default cloud layer
// (1500-4000 m), a runway at the origin along -Z, and a small low-poly aircraft ahead of the
// default camera.
#include "scene.h"

#include <cmath>

namespace scene {
namespace {

double smoothstep(double a, double b, double x) {
    const double t = std::fmin(std::fmax((x - a) / (b - a), 0.0), 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// Terrain height (m): flat around the runway, low hills further out, the mountain.
double terrain_height(double x, double z) {
    const double mx = x, mz = z + 8000.0;
    const double mountain = 3000.0 * std::exp(-(mx * mx + mz * mz) / (2.0 * 1700.0 * 1700.0));
    const double hills = 60.0 * (1.0 + std::sin(x * 0.0011) * std::cos(z * 0.0013)) *
                         smoothstep(2000.0, 5000.0, std::sqrt(x * x + z * z));
    return mountain + hills;
}

void add_vertex(Mesh& m, double x, double y, double z, double nx, double ny, double nz) {
    m.positions.insert(m.positions.end(), {float(x), float(y), float(z)});
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    m.normals.insert(m.normals.end(), {float(nx / len), float(ny / len), float(nz / len)});
    m.uvs.insert(m.uvs.end(), {0.0f, 0.0f});
}

Mesh terrain(uint32_t material) {
    Mesh m;
    m.material = material;
    const int n = 121;              // vertices per side
    const double extent = 24000.0;  // metres per side
    const double cell = extent / (n - 1);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double x = -0.5 * extent + i * cell, z = -0.5 * extent + j * cell;
            const double e = 1.0;
            const double dx = (terrain_height(x + e, z) - terrain_height(x - e, z)) / (2 * e);
            const double dz = (terrain_height(x, z + e) - terrain_height(x, z - e)) / (2 * e);
            add_vertex(m, x, terrain_height(x, z), z, -dx, 1.0, -dz);
        }
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            const uint32_t a = uint32_t(j * n + i), b = a + 1, c = a + uint32_t(n), d = c + 1;
            m.indices.insert(m.indices.end(), {a, c, b, b, c, d}); // counter-clockwise seen from above
        }
    return m;
}

// An axis-aligned box (the aircraft's parts), flat-shaded.
void add_box(Mesh& m, double x0, double y0, double z0, double x1, double y1, double z1) {
    const double c[2][3] = {{x0, y0, z0}, {x1, y1, z1}};
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            double n[3] = {0, 0, 0};
            n[axis] = side ? 1.0 : -1.0;
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const uint32_t base = uint32_t(m.positions.size() / 3);
            for (int k = 0; k < 4; ++k) {
                double p[3];
                p[axis] = c[side][axis];
                p[u] = c[(k == 1 || k == 2) ? 1 : 0][u];
                p[v] = c[k >= 2 ? 1 : 0][v];
                add_vertex(m, p[0], p[1], p[2], n[0], n[1], n[2]);
            }
            if (side) m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
            else m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
        }
}

} // namespace

Scene default_scene() {
    Scene s;
    s.materials = {Material{{0.8f, 0.8f, 0.8f, 1.0f}, -1},  // 0: default
                   Material{{0.16f, 0.2f, 0.1f, 1.0f}, -1}, // 1: terrain
                   Material{{0.07f, 0.07f, 0.075f, 1.0f}, -1}, // 2: runway
                   Material{{0.85f, 0.85f, 0.88f, 1.0f}, -1},  // 3: aircraft
                   Material{{0.7f, 0.1f, 0.08f, 1.0f}, -1}};   // 4: aircraft tail
    s.meshes.push_back(terrain(1));

    Mesh runway;
    runway.material = 2;
    add_box(runway, -22.5, 0.0, -3000.0, 22.5, 0.3, 0.0);
    s.meshes.push_back(std::move(runway));

    // A light aircraft, 12 m wingspan, flying north 45 m ahead of and 12 m below the default
    // camera (0, 350, 0).
    Mesh body;
    body.material = 3;
    body.vehicle = true;
    body.origin = {6.0, 338.0, -45.0};
    add_box(body, -0.7, -0.7, -4.0, 0.7, 0.7, 4.0);   // fuselage
    add_box(body, -6.0, -0.1, -1.0, 6.0, 0.1, 0.6);   // wings
    add_box(body, -2.0, -0.08, 3.0, 2.0, 0.08, 3.8);  // tailplane
    s.meshes.push_back(std::move(body));
    Mesh fin;
    fin.material = 4;
    fin.vehicle = true;
    fin.origin = {6.0, 338.0, -45.0};
    add_box(fin, -0.08, 0.0, 2.8, 0.08, 1.8, 3.9);
    s.meshes.push_back(std::move(fin));
    return s;
}

} // namespace scene
