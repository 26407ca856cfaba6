/* camera.c — a pinhole camera looking from the scene's eye at its look-at point. */
#include "demo.h"

camera make_camera(const scene *s, const options *o) {
    camera c;
    c.eye = s->eye;
    c.forward = normalize(sub(s->look_at, s->eye));
    c.right = normalize(cross(v3(0.0f, 1.0f, 0.0f), c.forward));
    c.up = cross(c.forward, c.right);
    c.tan_half_y = tanf(0.5f * s->fov_y * CT_PI / 180.0f);
    c.aspect = (float)o->width / (float)o->height;
    return c;
}

vec3 camera_ray(const camera *c, const options *o, float px, float py) {
    float x = (2.0f * px / (float)o->width - 1.0f) * c->tan_half_y * c->aspect;
    float y = (1.0f - 2.0f * py / (float)o->height) * c->tan_half_y;
    return normalize(add(c->forward, add(scale(c->right, x), scale(c->up, y))));
}

void project(const camera *c, const options *o, vec3 p, float *px, float *py) {
    vec3 d = sub(p, c->eye);
    float z = dot(d, c->forward);
    float x = dot(d, c->right) / (z * c->tan_half_y * c->aspect);
    float y = dot(d, c->up) / (z * c->tan_half_y);
    *px = 0.5f * (x + 1.0f) * (float)o->width;
    *py = 0.5f * (1.0f - y) * (float)o->height;
}

