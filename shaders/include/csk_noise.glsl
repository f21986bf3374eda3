// Tileable procedural noise: the formulas behind the base and detail noise volumes and
// the default weather map.
//
// Shared source: compiled as GLSL (float) by the generation shaders and as C++ (double,
// namespace csk::model, see libcloudsky/src/model/cloud_model.hpp) by the CPU reference
// renderer and the unit tests. Write only the common subset: `real` for scalars,
// vecN/ivecN/uvecN, no swizzles, no struct constructors, no arrays, CSK_INOUT(T) for
// inout parameters, and 0.5-style literals.

#ifndef CSK_NOISE_GLSL
#define CSK_NOISE_GLSL

// Integer hash of three values (PCG3D, Jarzynski and Olano 2020): bit-exact on CPU and GPU.
uvec3 csk_pcg3d(uvec3 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v = v ^ (v >> 16u);
    v.x += v.y * v.z;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    return v;
}

// Three uniform values in [0, 1] for a lattice cell, decorrelated by `salt` and `seed`.
vec3 csk_cell_random(ivec3 cell, uint salt, uint seed) {
    uvec3 key = uvec3(cell) ^ uvec3(seed * 0x9E3779B9u, salt * 0x85EBCA6Bu, (seed + salt) * 0xC2B2AE35u);
    return vec3(csk_pcg3d(key)) * (1.0 / 4294967296.0);
}

// Wraps lattice coordinates in [-1, period] into [0, period).
ivec3 csk_wrap_cell(ivec3 cell, int period) {
    return (cell + ivec3(period)) % ivec3(period);
}

// Distance from p to the nearest feature point of a tileable cellular grid (Worley 1996):
// one jittered point per cell, `period` cells per tile. p is in cell units within
// [0, period); the result is in cell units (about 0..1).
real csk_worley(vec3 p, int period, uint salt, uint seed) {
    vec3 cell_floor = floor(p);
    vec3 inside = p - cell_floor;
    ivec3 cell = ivec3(cell_floor);
    real nearest_sq = 9.0;
    for (int z = -1; z <= 1; ++z) {
        for (int y = -1; y <= 1; ++y) {
            for (int x = -1; x <= 1; ++x) {
                ivec3 offset = ivec3(x, y, z);
                vec3 feature = csk_cell_random(csk_wrap_cell(cell + offset, period), salt, seed);
                vec3 d = vec3(offset) + feature - inside;
                nearest_sq = min(nearest_sq, dot(d, d));
            }
        }
    }
    return sqrt(nearest_sq);
}

// Inverse Worley noise of a point q in [0,1)^3 (tile units): 1 at feature points, 0 far away.
real csk_inverse_worley(vec3 q, int period, uint salt, uint seed) {
    return 1.0 - clamp(csk_worley(q * real(period), period, salt, seed), 0.0, 1.0);
}

// Contribution of one lattice corner to gradient noise.
real csk_perlin_corner(ivec3 cell, ivec3 corner, vec3 inside, int period, uint salt, uint seed) {
    vec3 g = csk_cell_random(csk_wrap_cell(cell + corner, period), salt, seed) * 2.0 - vec3(1.0);
    real len = length(g);
    g = len > 1e-6 ? g / len : vec3(1.0, 0.0, 0.0);
    return dot(g, inside - vec3(corner));
}

// Tileable gradient noise (Perlin 1985, quintic fade), about -1..1. p in cell units within
// [0, period).
real csk_perlin(vec3 p, int period, uint salt, uint seed) {
    vec3 cell_floor = floor(p);
    vec3 f = p - cell_floor;
    ivec3 c = ivec3(cell_floor);
    vec3 w = f * f * f * (f * (f * 6.0 - vec3(15.0)) + vec3(10.0));
    real n000 = csk_perlin_corner(c, ivec3(0, 0, 0), f, period, salt, seed);
    real n100 = csk_perlin_corner(c, ivec3(1, 0, 0), f, period, salt, seed);
    real n010 = csk_perlin_corner(c, ivec3(0, 1, 0), f, period, salt, seed);
    real n110 = csk_perlin_corner(c, ivec3(1, 1, 0), f, period, salt, seed);
    real n001 = csk_perlin_corner(c, ivec3(0, 0, 1), f, period, salt, seed);
    real n101 = csk_perlin_corner(c, ivec3(1, 0, 1), f, period, salt, seed);
    real n011 = csk_perlin_corner(c, ivec3(0, 1, 1), f, period, salt, seed);
    real n111 = csk_perlin_corner(c, ivec3(1, 1, 1), f, period, salt, seed);
    real nx00 = mix(n000, n100, w.x);
    real nx10 = mix(n010, n110, w.x);
    real nx01 = mix(n001, n101, w.x);
    real nx11 = mix(n011, n111, w.x);
    return mix(mix(nx00, nx10, w.y), mix(nx01, nx11, w.y), w.z);
}

// Perlin fBm of q in [0,1)^3 (tile units) mapped to 0..1: `octaves` octaves starting at
// `period` cells per tile, each twice the frequency and half the amplitude.
real csk_perlin_fbm(vec3 q, int period, int octaves, uint salt, uint seed) {
    real sum = 0.0;
    real amplitude = 1.0;
    real total = 0.0;
    int p = period;
    for (int i = 0; i < octaves; ++i) {
        sum += amplitude * csk_perlin(q * real(p), p, salt + uint(i), seed);
        total += amplitude;
        amplitude *= 0.5;
        p *= 2;
    }
    // Gradient noise rarely leaves +-0.7: stretch to use the 0..1 range.
    return clamp(0.5 + 0.7 * sum / total, 0.0, 1.0);
}

// Inverse Worley fBm: three octaves from `period` cells per tile, weights 0.625/0.25/0.125.
real csk_worley_fbm(vec3 q, int period, uint salt, uint seed) {
    return 0.625 * csk_inverse_worley(q, period, salt, seed) +
           0.25 * csk_inverse_worley(q, period * 2, salt + 1u, seed) +
           0.125 * csk_inverse_worley(q, period * 4, salt + 2u, seed);
}

// The base noise volume at q in [0,1)^3 (one tile; texel centres at (i + 0.5) / 128):
// R Perlin-Worley (Perlin fBm times inverse Worley fBm), GBA inverse Worley at increasing
// frequencies, combined into an fBm by the density function.
vec4 csk_base_noise_texel(vec3 q, uint seed) {
    real perlin = csk_perlin_fbm(q, 4, 4, 1u, seed);
    real worley = csk_worley_fbm(q, 4, 10u, seed);
    real perlin_worley = clamp(perlin * (0.35 + 0.65 * worley) * 1.5, 0.0, 1.0);
    return vec4(perlin_worley, csk_inverse_worley(q, 8, 20u, seed),
                csk_inverse_worley(q, 16, 21u, seed), csk_inverse_worley(q, 32, 22u, seed));
}

// The detail noise volume at q in [0,1)^3 (texel centres at (i + 0.5) / 32): RGB inverse
// Worley at increasing frequencies; A unused (1).
vec4 csk_detail_noise_texel(vec3 q, uint seed) {
    return vec4(csk_inverse_worley(q, 2, 30u, seed), csk_inverse_worley(q, 4, 31u, seed),
                csk_inverse_worley(q, 8, 32u, seed), 1.0);
}

// The default weather map at uv in [0,1)^2 (texel centres at (i + 0.5) / 512), tileable:
// R coverage 0..1 in scattered fields, G 0 (reserved), B cloud type 0 stratus .. 1 cumulus.
vec4 csk_weather_texel(vec2 uv, uint seed) {
    vec3 q = vec3(uv.x, uv.y, 0.5);
    real fields = csk_perlin_fbm(q, 6, 4, 40u, seed);
    real cells = csk_inverse_worley(q, 24, 45u, seed);
    real coverage = clamp((fields - 0.42) * 3.0, 0.0, 1.0) * (0.55 + 0.45 * cells);
    real type = clamp((csk_perlin_fbm(q, 3, 2, 50u, seed) - 0.35) * 2.5, 0.0, 1.0);
    return vec4(coverage, 0.0, type, 1.0);
}

#endif // CSK_NOISE_GLSL
