/* describe.c — the test oracle (--describe): where each sphere lands in the picture and, where
 * the camera sees them, a ground point in its shadow and a lit twin of the same checker colour.
 * tests/c_examples.rs checks the rendered picture at those pixels. */
#include <math.h>
#include <stdio.h>

#include "demo.h"

/* Whether ground point p is what the camera sees through its pixel, inside the picture. */
static int ground_visible(const scene *s, const camera *c, const options *o, vec3 p, float *px, float *py) {
    vec3 d = sub(p, c->eye);
    float dist = sqrtf(dot(d, d));
    struct RTCRayHit rh;
    project(c, o, p, px, py);
    if (*px < 1.0f || *py < 1.0f || *px > (float)o->width - 2.0f || *py > (float)o->height - 2.0f) return 0;
    return ray_hit(s->scene, c->eye, scale(d, 1.0f / dist), 0.0f, &rh) &&
           rh.hit.geomID == s->ground_geom && fabsf(rh.ray.tfar - dist) < 1e-3f * dist;
}

/* Whether ground point p sees light k. */
static int sees_light(const scene *s, vec3 p, int k) {
    vec3 d = sub(s->lights[k].position, p);
    float dist = sqrtf(dot(d, d));
    return !ray_blocked(s->scene, add(p, v3(0.0f, 1e-3f, 0.0f)), scale(d, 1.0f / dist), dist);
}

/* The irradiance at ground point p from every light, or (`visible_only`) from those it sees. */
static float irradiance(const scene *s, vec3 p, int visible_only) {
    float e = 0.0f;
    for (int k = 0; k < (int)s->light_count; ++k) {
        vec3 d = sub(s->lights[k].position, p);
        float dist2 = dot(d, d);
        rgb i = s->lights[k].intensity;
        if (!visible_only || sees_light(s, p, k)) e += (i.r + i.g + i.b) / 3.0f * (d.y / sqrtf(dist2)) / dist2;
    }
    return e;
}

/* How many lights ground point p sees. */
static int lights_seen(const scene *s, vec3 p) {
    int seen = 0;
    for (int k = 0; k < (int)s->light_count; ++k) seen += sees_light(s, p, k);
    return seen;
}

/* Whether the ground around p (p and four points 0.06 away) is seen by the camera, lies inside
 * one checker square, and is in light k's shadow (k >= 0) or sees every light (k < 0). */
static int ground_patch(const scene *s, const camera *c, const options *o, vec3 p, int k) {
    static const float around[5][2] = {{0, 0}, {0.06f, 0}, {-0.06f, 0}, {0, 0.06f}, {0, -0.06f}};
    float fx = p.x - floorf(p.x), fz = p.z - floorf(p.z), px, py;
    if (fx < 0.1f || fx > 0.9f || fz < 0.1f || fz > 0.9f) return 0;
    for (int i = 0; i < 5; ++i) {
        vec3 q = add(p, v3(around[i][0], 0.0f, around[i][1]));
        if (!ground_visible(s, c, o, q, &px, &py)) return 0;
        if (k >= 0 ? sees_light(s, q, k) : lights_seen(s, q) < (int)s->light_count) return 0;
    }
    return 1;
}

/* The textured ground: a wet point that the camera sees and every light reaches, the first
 * along rows of ground points from the front, and the nearest such dry point. */
static void describe_puddles(const scene *s, const options *o, const camera *c) {
    vec3 wet = v3(0.0f, -1.0f, 0.0f), dry = wet;
    float best = INFINITY, wx, wy, dx, dy;
    for (int pass = 0; pass < 2; ++pass) {
        for (float z = -1.5f; z < 6.0f; z += 0.05f) {
            for (float x = -4.0f; x < 4.0f; x += 0.05f) {
                vec3 p = v3(x, 0.0f, z), d = sub(p, wet);
                float w = wetness(p);
                if (pass == 0 ? wet.y == 0.0f || w < 1.0f : w > 0.0f || dot(d, d) >= best) continue;
                if (!ground_patch(s, c, o, p, -1)) continue;
                if (pass == 0) wet = p; else { dry = p; best = dot(d, d); }
            }
        }
    }
    if (dry.y < 0.0f) return;
    project(c, o, wet, &wx, &wy);
    project(c, o, dry, &dx, &dy);
    printf("ground wet_x=%.1f wet_y=%.1f dry_x=%.1f dry_y=%.1f\n", wx, wy, dx, dy);
}

void describe(const scene *s, const options *o, const camera *c) {
    static const float offsets[8][2] = {{2, 0}, {-2, 0}, {0, 2}, {0, -2}, {2, 2}, {-2, -2}, {2, -2}, {-2, 2}};
    for (unsigned k = 0; k < s->sphere_count; ++k) {
        const float *sp = s->sphere_data + 4 * k;
        const cook_torrance_material *m = &s->materials[k];
        vec3 center = v3(sp[0], sp[1], sp[2]);
        float px, py, ex, ey;
        project(c, o, center, &px, &py);
        project(c, o, add(center, scale(c->up, sp[3])), &ex, &ey);
        printf("sphere %s m=%.2f m_y=%.2f form=%s x=%.1f y=%.1f r=%.1f", s->sphere_names[k],
               m->roughness, m->roughness_y > 0.0f ? m->roughness_y : m->roughness,
               m->form == COOK_TORRANCE_FORM_TOG1982 ? "tog1982" : "physical", px, py,
               sqrtf((ex - px) * (ex - px) + (ey - py) * (ey - py)));
        /* For each light, walk from the point of contact away from it over the part of the
         * sphere's shadow that the camera sees, take the middle of that run, and keep it if the
         * lights it misses bring at least 40% of its irradiance; its lit twin must get every
         * light and the same irradiance to within 25%. */
        for (int k = 0; k < (int)s->light_count; ++k) {
            vec3 from = s->lights[k].position, contact = v3(center.x, 0.0f, center.z);
            vec3 away = normalize(v3(contact.x - from.x, 0.0f, contact.z - from.z));
            float first = -1.0f, last = -1.0f, gx, gy, lx = 0.0f, ly = 0.0f;
            for (float step = 0.0f; step < 3.0f; step += 0.02f) {
                vec3 g = add(contact, scale(away, step));
                if (ground_patch(s, c, o, g, k)) {
                    if (first < 0.0f) first = step;
                    last = step;
                } else if (first >= 0.0f) {
                    break;
                }
            }
            if (first < 0.0f) continue;
            vec3 g = add(contact, scale(away, 0.5f * (first + last)));
            float e_all = irradiance(s, g, 0), e_seen = irradiance(s, g, 1);
            if (e_seen > 0.6f * e_all || !ground_visible(s, c, o, g, &gx, &gy)) continue;
            int found = 0;
            for (int t = 0; t < 8 && !found; ++t) {
                vec3 twin = add(g, v3(offsets[t][0], 0.0f, offsets[t][1]));
                found = ground_patch(s, c, o, twin, -1) && ground_visible(s, c, o, twin, &lx, &ly) &&
                        fabsf(irradiance(s, twin, 0) - e_all) <= 0.25f * e_all;
            }
            if (found) {
                printf(" shadow_x=%.1f shadow_y=%.1f lit_x=%.1f lit_y=%.1f", gx, gy, lx, ly);
                break;
            }
        }
        printf("\n");
    }
    if (s->ground_map) describe_puddles(s, o, c);
}
