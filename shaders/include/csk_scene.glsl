// The host's scene as the cloud and temporal passes read it (CSK_FLAG_SCENE): the distance
// along a pixel's view ray to the geometry in the host's depth image. The including shader
// declares `scene_depth` (sampler2D) and has the frame parameters `u` and has_flag().
#ifndef CSK_SCENE_GLSL
#define CSK_SCENE_GLSL

// The march images keep distances (the cloud's, the scene's) in half floats, in units of
// 256 m: up to 16,700 km (max_distance_m is at most 1e7 m) at a relative precision of 1e-3.
// In metres a half float ends at 65.5 km: a flight simulator's terrain and the far field's
// clouds lie beyond it.
const float CSK_MARCH_DISTANCE_UNIT = 256.0;

// "No scene surface on this ray" (the far plane, or no scene), and the farthest a surface
// can be: 16,000 km, within the march images' range.
const float CSK_NO_SCENE = 1.6e7;

// Metres from the camera to the scene surface seen at `pixel`, whose view ray goes through
// `ndc`; CSK_NO_SCENE where the depth holds no geometry (the far plane) or there is no scene.
float csk_scene_distance(ivec2 pixel, vec2 ndc) {
    if (!has_flag(CSK_FLAG_SCENE)) return CSK_NO_SCENE;
    float d = texelFetch(scene_depth, pixel, 0).r;
    if ((d - u.scene.x) * u.scene.y >= 0.0) return CSK_NO_SCENE; // at or beyond the far plane
    // The inverse projection of (ndc, depth) is the surface point, camera-relative; an
    // infinite far plane's w goes to 0 far away, hence the guard.
    vec4 p = u.world_from_clip * vec4(ndc, d, 1.0);
    if (!(abs(p.w) > 0.0)) return CSK_NO_SCENE;
    return min(length(p.xyz / p.w), CSK_NO_SCENE);
}

// A distance as the temporal pass keeps it beside each history pixel (8 bits, logarithmic:
// about 7% a step up to CSK_NO_SCENE), to tell a history pixel of other geometry from the
// pixel's own.
float csk_scene_code(float t) {
    return t >= CSK_NO_SCENE ? 1.0 : log2(1.0 + t) / log2(1.0 + CSK_NO_SCENE);
}

// Whether samples seeing scene distances a and b may stand for one another: the same
// surface (within 10%), or both open sky.
bool csk_same_surface(float a, float b) {
    return abs(a - b) <= 0.1 * max(a, b);
}

#endif // CSK_SCENE_GLSL
