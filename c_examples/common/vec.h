/* vec.h — the small vector and colour helpers the examples share, and pi. */
#ifndef CT_EXAMPLES_VEC_H
#define CT_EXAMPLES_VEC_H

#include <math.h>

#include "cook_torrance.h"

/* pi, typed once for every example. */
#define CT_PI 3.14159265358979323846f

typedef cook_torrance_vec3 vec3;

static inline vec3 v3(float x, float y, float z) { vec3 r = {x, y, z}; return r; }
static inline vec3 add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline vec3 sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline vec3 scale(vec3 a, float s) { return v3(a.x * s, a.y * s, a.z * s); }
static inline float dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline vec3 cross(vec3 a, vec3 b) {
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline vec3 normalize(vec3 a) { return scale(a, 1.0f / sqrtf(dot(a, a))); }

typedef cook_torrance_rgb rgb;
static inline rgb rgb3(float r, float g, float b) { rgb c = {r, g, b}; return c; }
static inline rgb rgb_mul(rgb a, rgb b) { return rgb3(a.r * b.r, a.g * b.g, a.b * b.b); }
static inline rgb rgb_scale(rgb a, float s) { return rgb3(a.r * s, a.g * s, a.b * s); }
static inline rgb rgb_add(rgb a, rgb b) { return rgb3(a.r + b.r, a.g + b.g, a.b + b.b); }
static inline float rgb_max(rgb a) { return fmaxf(a.r, fmaxf(a.g, a.b)); }

#endif
