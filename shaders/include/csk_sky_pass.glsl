// The sky's tables as the cloud and temporal passes read them (bindings CSK_BINDING_SKY_*,
// written by the atmosphere pass), and what they draw with them: the sky or ground behind
// the clouds, and the aerial perspective of clouds and of the host's scene. The including
// shader has the frame parameters `u` and has_flag(); csk_sky.glsl does the arithmetic.
#ifndef CSK_SKY_PASS_GLSL
#define CSK_SKY_PASS_GLSL

layout(set = 0, binding = CSK_BINDING_SKY_TRANSMITTANCE) uniform sampler2D sky_transmittance;
layout(set = 0, binding = CSK_BINDING_SKY_VIEW) uniform sampler2D sky_view;
layout(set = 0, binding = CSK_BINDING_SKY_AERIAL) uniform sampler3D sky_aerial;
layout(set = 0, binding = CSK_BINDING_CLOUD_SHADOW) uniform sampler2DArray cloud_shadow;
layout(set = 0, binding = CSK_BINDING_SKY_AERIAL_SUN) uniform sampler3D sky_aerial_sun;
layout(set = 0, binding = CSK_BINDING_SKY_SHAFTS) uniform sampler3D sky_shafts;

#include "cloudsky/cloudsky_shadow.glsl"

// The sun's transmittance through the clouds at camera-relative point p, from the view's
// cloud shadow map (1 without one: u.shadow.x = 0, a uniform branch).
float cloud_shadow_at(vec3 p) {
    if (u.shadow.x < 0.5) return 1.0;
    return csk_cloud_shadow_transmittance(cloud_shadow, u.shadow_from_camera, int(u.shadow.x), u.shadow.y, p);
}

// A table of n texels at uv (0 and 1 at the first and last texels' centres), clamped:
// through the sampler, or with CSK_FLAG_EXACT_FILTER at float precision (as the CPU
// reference reads it). The size is the caller's constant: a size query per read is another
// trip through the texture unit before the read can start.
vec3 read_table_2d(sampler2D table, vec2 n, vec2 uv) {
    if (!has_flag(CSK_FLAG_EXACT_FILTER))
        return textureLod(table, (clamp(uv, 0.0, 1.0) * (n - 1.0) + 0.5) / n, 0.0).rgb;
    vec2 texel = clamp(uv, 0.0, 1.0) * (n - 1.0);
    ivec2 i0 = min(ivec2(floor(texel)), ivec2(n) - 1);
    ivec2 i1 = min(i0 + 1, ivec2(n) - 1);
    vec2 f = texel - vec2(i0);
    return mix(mix(texelFetch(table, i0, 0).rgb, texelFetch(table, ivec2(i1.x, i0.y), 0).rgb, f.x),
               mix(texelFetch(table, ivec2(i0.x, i1.y), 0).rgb, texelFetch(table, i1, 0).rgb, f.x), f.y);
}

// An aerial volume (the view's, or its sun's share) at texture coordinates uvw (texel centres
// at (i + 0.5) / n), clamped.
vec4 read_aerial(sampler3D volume, vec3 uvw) {
    if (!has_flag(CSK_FLAG_EXACT_FILTER)) return textureLod(volume, uvw, 0.0);
    int n = int(CSK_AERIAL_SIZE);
    vec3 texel = clamp(uvw * float(n) - 0.5, 0.0, float(n - 1));
    ivec3 i0 = min(ivec3(floor(texel)), ivec3(n - 1));
    ivec3 i1 = min(i0 + 1, ivec3(n - 1));
    vec3 f = texel - vec3(i0);
    vec4 c00 = mix(texelFetch(volume, ivec3(i0.x, i0.y, i0.z), 0), texelFetch(volume, ivec3(i1.x, i0.y, i0.z), 0), f.x);
    vec4 c10 = mix(texelFetch(volume, ivec3(i0.x, i1.y, i0.z), 0), texelFetch(volume, ivec3(i1.x, i1.y, i0.z), 0), f.x);
    vec4 c01 = mix(texelFetch(volume, ivec3(i0.x, i0.y, i1.z), 0), texelFetch(volume, ivec3(i1.x, i0.y, i1.z), 0), f.x);
    vec4 c11 = mix(texelFetch(volume, ivec3(i0.x, i1.y, i1.z), 0), texelFetch(volume, ivec3(i1.x, i1.y, i1.z), 0), f.x);
    return mix(mix(c00, c10, f.y), mix(c01, c11, f.y), f.z);
}

// The aerial perspective `distance` metres along the ray through screen position uv
// (csk_aerial_value), or none when it is off. With the light shafts (a cloud shadow map,
// u.shadow.z) the sun's single scattering is taken away in proportion to the part of the ray
// the map shadows (the view's light-shaft volume, at the aerial volume's coordinates); the
// rest (the sky's light, higher orders) stays.
vec4 aerial_at(vec2 uv, float distance) {
    if (u.atmosphere.z < 0.5) return vec4(0.0, 0.0, 0.0, 1.0);
    vec3 uvw = csk_aerial_coords(uv, distance, u.atmosphere.y);
    vec4 aerial = csk_aerial_value(read_aerial(sky_aerial, uvw), distance, u.atmosphere.y);
    if (u.shadow.z > 0.5) { // a uniform branch
        float shadowed = 1.0 - clamp(textureLod(sky_shafts, uvw, 0.0).r, 0.0, 1.0);
        if (shadowed > 0.0) {
            vec3 sun_part = csk_aerial_value(vec4(read_aerial(sky_aerial_sun, uvw).rgb, 1.0), distance,
                                             u.atmosphere.y).rgb;
            aerial.rgb = max(aerial.rgb - sun_part * shadowed, vec3(0.0));
        }
    }
    return aerial;
}

// What is behind the clouds where no host geometry is: the ground `t_ground` metres away
// (< 0: none), in the clouds' shadow, through the aerial perspective, or the sky with the
// sun's disc.
vec3 sky_background(vec3 dir, vec3 sun, float t_ground, vec2 uv) {
    if (t_ground >= 0.0) {
        vec3 ground = csk_ground_lit(sun, u.sun_ground.xyz * cloud_shadow_at(dir * t_ground), u.atmosphere.w);
        return csk_apply_aerial(ground, 1.0, aerial_at(uv, t_ground), u.sun.w);
    }
    float r = u.atmosphere.x;
    vec3 radiance = read_table_2d(sky_view, vec2(CSK_SKY_VIEW_WIDTH, CSK_SKY_VIEW_HEIGHT),
                                  csk_sky_view_coords(dir, sun, u.sun_ground.w)) * u.sun.w;
    if (csk_sees_sun_disc(dir, sun, r))
        radiance += read_table_2d(sky_transmittance, vec2(CSK_TRANSMITTANCE_WIDTH, CSK_TRANSMITTANCE_HEIGHT),
                                  csk_transmittance_uv(r, dir.y)) * (20.0 * u.sun.w);
    return radiance;
}

#endif // CSK_SKY_PASS_GLSL
