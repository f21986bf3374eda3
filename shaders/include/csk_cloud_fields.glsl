// The cloud field as the passes sample it: the noise volumes and the weather map (bindings
// as in the cloud pass), their texture coordinates at a camera-relative point, and the cheap
// density from a weather and a base-noise texel, in the layer select_layer() chose. Shared by
// the cloud pass (clouds.comp) and the cloud shadow pass (cloud_shadow.comp). The including
// shader has the frame parameters `u` and has_flag() (CSK_FLAG_EXACT_FILTER).
#ifndef CSK_CLOUD_FIELDS_GLSL
#define CSK_CLOUD_FIELDS_GLSL

layout(set = 0, binding = CSK_BINDING_BASE_NOISE) uniform sampler3D base_noise;
layout(set = 0, binding = CSK_BINDING_DETAIL_NOISE) uniform sampler3D detail_noise;
// The weather maps: one array layer per cloud layer with a map of its own (layer_weather.z).
layout(set = 0, binding = CSK_BINDING_WEATHER) uniform sampler2DArray weather_map;
layout(set = 0, binding = CSK_BINDING_WEATHER_TARGET) uniform sampler2DArray weather_target;

// Trilinear REPEAT filtering at float precision. Hardware samplers interpolate with 8-bit
// weights (1/256 of a texel), and the weather map's coverage threshold turns that into
// an opacity bias of thin, distant cloud of up to 0.015 (docs/validation.md). The volumes'
// sizes are powers of two, so `& (n - 1)` wraps indices, negative ones included.
vec4 sample_3d(sampler3D tex, vec3 uvw) {
    if (!has_flag(CSK_FLAG_EXACT_FILTER)) return textureLod(tex, uvw, 0.0);
    int n = textureSize(tex, 0).x;
    vec3 texel = fract(uvw) * float(n) - 0.5;
    vec3 base = floor(texel);
    vec3 f = texel - base;
    ivec3 i0 = ivec3(base) & (n - 1);
    ivec3 i1 = (i0 + 1) & (n - 1);
    vec4 c00 = mix(texelFetch(tex, ivec3(i0.x, i0.y, i0.z), 0), texelFetch(tex, ivec3(i1.x, i0.y, i0.z), 0), f.x);
    vec4 c10 = mix(texelFetch(tex, ivec3(i0.x, i1.y, i0.z), 0), texelFetch(tex, ivec3(i1.x, i1.y, i0.z), 0), f.x);
    vec4 c01 = mix(texelFetch(tex, ivec3(i0.x, i0.y, i1.z), 0), texelFetch(tex, ivec3(i1.x, i0.y, i1.z), 0), f.x);
    vec4 c11 = mix(texelFetch(tex, ivec3(i0.x, i1.y, i1.z), 0), texelFetch(tex, ivec3(i1.x, i1.y, i1.z), 0), f.x);
    return mix(mix(c00, c10, f.y), mix(c01, c11, f.y), f.z);
}

// Bilinear REPEAT filtering of array layer `map` (a whole number) of a weather image.
vec4 sample_map(sampler2DArray tex, vec2 uv, float map) {
    if (!has_flag(CSK_FLAG_EXACT_FILTER)) return textureLod(tex, vec3(uv, map), 0.0);
    int n = textureSize(tex, 0).x;
    int m = int(map);
    vec2 texel = fract(uv) * float(n) - 0.5;
    vec2 base = floor(texel);
    vec2 f = texel - base;
    ivec2 i0 = ivec2(base) & (n - 1);
    ivec2 i1 = (i0 + 1) & (n - 1);
    return mix(mix(texelFetch(tex, ivec3(i0, m), 0), texelFetch(tex, ivec3(i1.x, i0.y, m), 0), f.x),
               mix(texelFetch(tex, ivec3(i0.x, i1.y, m), 0), texelFetch(tex, ivec3(i1, m), 0), f.x), f.y);
}

float g_layer_map = 0.0; // the weather map the selected layer reads (select_layer)

// The weather at uv in the selected layer's map, blended toward a running transition's
// target (a branch on a frame parameter, so every invocation takes the same path).
vec4 weather_at(vec2 uv) {
    vec4 w = sample_map(weather_map, uv, g_layer_map);
    if (u.light.z > 0.0) w = mix(w, sample_map(weather_target, uv, g_layer_map), u.light.z);
    return w;
}

// The layer the samples being taken belong to (select_layer): its altitudes relative to the
// camera, coverage multiplier, cloud type (< 0: the map's), weather offset and map.
float g_layer_bottom = 0.0;
float g_layer_top = 1.0;
float g_layer_coverage = 0.0;
float g_layer_type = -1.0;
vec2 g_layer_weather = vec2(0.0);
uint g_layer_index = 0u;
void select_layer(uint k) {
    g_layer_index = k;
    vec4 layer = u.layers[k];
    g_layer_bottom = layer.x;
    g_layer_top = layer.y;
    g_layer_coverage = layer.z;
    g_layer_type = layer.w;
    g_layer_weather = u.layer_weather[k].xy;
    g_layer_map = u.layer_weather[k].z;
}

// Height fraction within the layer of a point at relative altitude `rel_alt`.
float height_fraction(float rel_alt) {
    return (rel_alt - g_layer_bottom) / (g_layer_top - g_layer_bottom);
}

// Texture coordinates of camera-relative point p (relative altitude `rel_alt`).
vec2 weather_uv(vec3 p) {
    return (vec2(p.x, p.z) + g_layer_weather) * u.weather.z;
}
vec3 base_uvw(vec3 p, float rel_alt) {
    return (vec3(p.x, rel_alt, p.z) + u.base_noise.xyz) * u.base_noise.w;
}
vec3 detail_uvw(vec3 p, float rel_alt) {
    return (vec3(p.x, rel_alt, p.z) + u.detail_noise.xyz) * u.detail_noise.w;
}

// The weather's coverage at a point of the layer, and its cloud type.
float layer_coverage(vec4 weather) {
    return weather.x * g_layer_coverage;
}
float layer_type(vec4 weather) {
    return g_layer_type < 0.0 ? weather.z : g_layer_type;
}

// The cheap density from the weather texel and the base noise texel of a point.
float base_density_from(vec4 weather, vec4 base, float h) {
    return csk_base_density(base, layer_coverage(weather), layer_type(weather), h);
}

// The thin high layer's optical depth on the line from camera-relative point p toward `sun`
// (0.5.1: the sheet shadows what lies below it): -ln(1 - its opacity) where the line crosses
// it, 0 without the sheet or a crossing ahead. (csk_geometry.glsl and csk_cloud_model.glsl
// come first in the including shader.)
float cirrus_optical_depth_toward(vec3 p, vec3 sun) {
    if (u.cirrus.y <= 0.0) return 0.0;
    float s0 = 0.0;
    float s1 = 0.0;
    if (!csk_line_sphere_crossings(p, sun, u.geometry.x, u.cirrus.x, s0, s1) || s1 <= 0.0) return 0.0;
    vec3 q = p + sun * (s0 > 0.0 ? s0 : s1);
    vec4 noise = sample_3d(base_noise, csk_cirrus_uvw(q.x, q.z, u.base_noise.xyz, u.base_noise.w));
    return -log(1.0 - csk_cirrus_opacity(noise, u.cirrus.y));
}

#endif // CSK_CLOUD_FIELDS_GLSL
