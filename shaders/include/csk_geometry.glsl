// Ray geometry of the spherical cloud shell, camera-relative and stable in single
// precision for any planet radius (a flat slab is the infinite-radius limit).
//
// The camera sits at the origin at altitude h above a planet of radius R whose centre is
// at (0, -(R + h), 0). Altitudes are passed relative to the camera (delta = a - h), and
// every formula below avoids subtracting large, nearly equal numbers.
//
// Shared source: GLSL (float) and C++ (double); see csk_noise.glsl for the rules.

#ifndef CSK_GEOMETRY_GLSL
#define CSK_GEOMETRY_GLSL

// The two distances (t_near <= t_far, possibly negative: behind the camera) at which a
// ray from the camera with vertical direction component `dir_y` crosses the sphere of
// altitude h + delta, where rh = R + h. Returns false when the ray misses that sphere.
// Solves t^2 + 2 rh dir_y t - delta (2 rh + delta) = 0 without cancellation.
bool csk_sphere_crossings(real dir_y, real rh, real delta, CSK_INOUT(real) t_near,
                          CSK_INOUT(real) t_far) {
    real k = delta / rh;
    real disc = dir_y * dir_y + k * (2.0 + k); // discriminant / rh^2
    if (disc < 0.0) return false;
    real q = sqrt(disc);
    real c = delta * (2.0 + k); // = -(product of the roots) / rh
    real big;   // the root computed directly
    real small; // the root from the product, free of cancellation
    if (dir_y >= 0.0) {
        big = -rh * (dir_y + q);
        small = c / max(dir_y + q, 1e-30);
    } else {
        big = rh * (q - dir_y);
        small = -c / max(q - dir_y, 1e-30);
    }
    t_near = min(big, small);
    t_far = max(big, small);
    return true;
}

// The segment [t0, t1] of the ray that lies inside the sphere of altitude h + delta,
// clipped to t >= 0. Returns false when empty.
bool csk_inside_sphere(real dir_y, real rh, real delta, CSK_INOUT(real) t0, CSK_INOUT(real) t1) {
    real a = 0.0;
    real b = 0.0;
    if (!csk_sphere_crossings(dir_y, rh, delta, a, b)) return false;
    t0 = max(a, 0.0);
    t1 = b;
    return t1 > t0;
}

// Distance to the first crossing of the ground sphere (altitude 0, delta_ground = -h) in
// front of the camera, or a negative value when the ray does not hit the ground.
real csk_ground_distance(real dir_y, real rh, real delta_ground) {
    real a = 0.0;
    real b = 0.0;
    if (delta_ground >= 0.0) return -1.0; // camera at or below the ground: treat as no ground
    if (!csk_sphere_crossings(dir_y, rh, delta_ground, a, b)) return -1.0;
    return a >= 0.0 ? a : -1.0;
}

// The (up to two) segments of the ray inside the cloud shell between altitudes
// h + delta_bottom and h + delta_top, ending at `t_end` (ground hit or march limit).
// Returns how many segments (0, 1 or 2); segment 0 is nearer.
int csk_layer_segments(real dir_y, real rh, real delta_bottom, real delta_top, real t_end,
                       CSK_INOUT(vec2) seg0, CSK_INOUT(vec2) seg1) {
    real top0 = 0.0;
    real top1 = 0.0;
    if (!csk_inside_sphere(dir_y, rh, delta_top, top0, top1)) return 0;
    top1 = min(top1, t_end);
    real bottom0 = 0.0;
    real bottom1 = 0.0;
    int count = 0;
    if (csk_inside_sphere(dir_y, rh, delta_bottom, bottom0, bottom1)) {
        // Inside the top sphere minus inside the bottom sphere.
        real a1 = min(top1, bottom0);
        if (a1 > top0) {
            seg0 = vec2(top0, a1);
            count = 1;
        }
        real b0 = max(top0, bottom1);
        if (top1 > b0) {
            if (count == 0) {
                seg0 = vec2(b0, top1);
            } else {
                seg1 = vec2(b0, top1);
            }
            count += 1;
        }
    } else if (top1 > top0) {
        seg0 = vec2(top0, top1);
        count = 1;
    }
    return count;
}

// The two distances (s_near <= s_far) at which the line o + s d (d a unit vector, o
// camera-relative, s of any sign) crosses the sphere of altitude h + delta, where rh = R + h.
// Returns false when the line misses it. With f = o - centre: s^2 + 2 b s + c = 0, b = f.d,
// c = |f|^2 - (rh + delta)^2 written as |o|^2 + 2 rh (o.y - delta) - delta^2 (no rh^2 terms);
// the root nearer zero comes from the product of the roots, free of cancellation.
bool csk_line_sphere_crossings(vec3 o, vec3 d, real rh, real delta, CSK_INOUT(real) s_near,
                               CSK_INOUT(real) s_far) {
    real b = dot(o, d) + rh * d.y;
    real c = dot(o, o) + 2.0 * rh * (o.y - delta) - delta * delta;
    real disc = b * b - c;
    if (disc < 0.0) return false;
    real q = sqrt(disc);
    real big = b >= 0.0 ? -(b + q) : q - b; // the root of larger magnitude
    real small = abs(big) > 0.0 ? c / big : 0.0;
    s_near = min(big, small);
    s_far = max(big, small);
    return true;
}

// The (up to two) intervals of the line o + s d, s >= 0, inside the cloud shell between
// altitudes h + delta_bottom and h + delta_top (csk_layer_segments for a line that does not
// start at the camera: the cloud shadow's sun lines). Returns how many; seg0 is nearer o.
int csk_line_layer_segments(vec3 o, vec3 d, real rh, real delta_bottom, real delta_top,
                            CSK_INOUT(vec2) seg0, CSK_INOUT(vec2) seg1) {
    real top0 = 0.0;
    real top1 = 0.0;
    if (!csk_line_sphere_crossings(o, d, rh, delta_top, top0, top1)) return 0;
    top0 = max(top0, 0.0);
    if (top1 <= top0) return 0;
    real bottom0 = 0.0;
    real bottom1 = 0.0;
    if (!csk_line_sphere_crossings(o, d, rh, delta_bottom, bottom0, bottom1) || bottom1 <= top0 ||
        bottom0 >= top1) {
        seg0 = vec2(top0, top1);
        return 1;
    }
    int count = 0;
    if (bottom0 > top0) {
        seg0 = vec2(top0, bottom0);
        count = 1;
    }
    if (top1 > bottom1) {
        if (count == 0) {
            seg0 = vec2(max(bottom1, top0), top1);
        } else {
            seg1 = vec2(max(bottom1, top0), top1);
        }
        count += 1;
    }
    return count;
}

// Altitude of the camera-relative point p above the camera's altitude, on the sphere:
// |p - centre| - rh, written so that it stays exact for tiny |p| and huge rh.
real csk_relative_altitude(vec3 p, real rh) {
    real d2 = p.x * p.x + p.z * p.z;
    real vertical = rh + p.y;
    return p.y + d2 / (sqrt(d2 + vertical * vertical) + abs(vertical));
}

// Unit "up" (away from the planet centre) at the camera-relative point p.
vec3 csk_local_up(vec3 p, real rh) {
    return normalize(vec3(p.x, rh + p.y, p.z));
}

#endif // CSK_GEOMETRY_GLSL
