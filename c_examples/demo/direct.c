/* direct.c — the lecture's renderer, I = amb + dif + k_s I_s S: ambient, the point lights
 * (render.c) and mirror bounces. */
#define _POSIX_C_SOURCE 200809L

#include "demo.h"
#include "timing.h"

void direct_ambient(render_job *job, tile_state *t, int count) {
    const scene *s = job->s;
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        rgb amb = rgb_mul(s->ambient, t->hit[i].diffuse); /* the lecture's I_a R_a */
        t->radiance[i] = rgb_add(t->radiance[i], rgb_mul(t->throughput[i], amb));
    }
}


/* Continues each live path on a glossy hit (no diffuse term, as the metals and the glass, or
 * m < 0.1 both ways, as the puddles of the textured ground) as a mirror reflection weighted by
 * k_s·F(n·v), the direction spread by the roughness along the tangent and the bitangent, so
 * that rough and brushed metals reflect blurrily as samples accumulate. Rough diffuse surfaces
 * end the path: their look is the lecture's direct lighting. */
int direct_bounce(render_job *job, tile_state *t, int count, rng *rngs) {
    const scene *s = job->s;
    double t0 = now();
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        const shading_point *h = &t->hit[i];
        const cook_torrance_material *m = &s->materials[h->material];
        vec3 n = h->n, v = h->v;
        float cos_o = fminf(1.0f, fmaxf(0.0f, dot(n, v)));
        float m_x = h->roughness, m_y = h->roughness_y > 0.0f ? h->roughness_y : h->roughness;
        rgb f;
        if (!ok(cook_torrance_fresnel(m, cos_o, &f))) return 0;
        rgb w = rgb_mul(rgb_mul(f, m->specular), t->throughput[i]);
        /* The frame of the roughnesses: t made orthogonal to n, and n × t. */
        vec3 tx = normalize(sub(h->t, scale(n, dot(n, h->t)))), ty = cross(n, tx);
        vec3 r = sub(scale(n, 2.0f * dot(n, v)), v);
        float j0 = rng_float(&rngs[i]) - 0.5f, j1 = rng_float(&rngs[i]) - 0.5f, j2 = rng_float(&rngs[i]) - 0.5f;
        r = normalize(add(add(r, scale(tx, j0 * m_x)), add(scale(ty, j1 * m_y), scale(n, j2 * sqrtf(m_x * m_y)))));
        int glossy = rgb_max(h->diffuse) <= 0.0f || fmaxf(m_x, m_y) < 0.1f;
        if (!glossy || rgb_max(w) < 1e-3f || dot(r, n) <= 0.0f) {
            t->alive[i] = 0;
            continue;
        }
        t->throughput[i] = w;
        t->origin[i] = add(t->hit_p[i], scale(n, 1e-3f));
        t->dir[i] = r;
        ++t->bounce_rays;
    }
    t->shading_seconds += now() - t0;
    return 1;
}
