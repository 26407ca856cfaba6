/* direct.c — the lecture's renderer, I = amb + dif + k_s I_s S: ambient, the point lights
 * (render.c) and mirror bounces. */
#define _POSIX_C_SOURCE 200809L

#include "demo.h"
#include "timing.h"

void direct_ambient(render_job *job, tile_state *t, int count) {
    const scene *s = job->s;
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        const cook_torrance_material *m = &s->materials[t->hit_material[i]];
        rgb amb = rgb_mul(s->ambient, m->diffuse); /* the lecture's I_a R_a */
        t->radiance[i] = rgb_add(t->radiance[i], rgb_mul(t->throughput[i], amb));
    }
}


/* Continues each live path on a purely specular material (no diffuse term: the metals and
 * the glass) as a mirror reflection weighted by k_s·F(n·v), the direction spread by the
 * roughness so that rough metals reflect blurrily as samples accumulate. Diffuse materials
 * end the path: their look is the lecture's direct lighting. */
int direct_bounce(render_job *job, tile_state *t, int count, rng *rngs) {
    const scene *s = job->s;
    double t0 = now();
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        const cook_torrance_material *m = &s->materials[t->hit_material[i]];
        vec3 n = t->hit_n[i], v = t->hit_v[i];
        float cos_o = fminf(1.0f, fmaxf(0.0f, dot(n, v)));
        rgb f;
        if (!ok(cook_torrance_fresnel(m, cos_o, &f))) return 0;
        rgb w = rgb_mul(rgb_mul(f, m->specular), t->throughput[i]);
        vec3 r = sub(scale(n, 2.0f * dot(n, v)), v);
        vec3 jitter = v3(rng_float(&rngs[i]) - 0.5f, rng_float(&rngs[i]) - 0.5f, rng_float(&rngs[i]) - 0.5f);
        r = normalize(add(r, scale(jitter, m->roughness)));
        if (rgb_max(m->diffuse) > 0.0f || rgb_max(w) < 1e-3f || dot(r, n) <= 0.0f) {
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
