/* path.c — the path tracer: next-event estimation of the sky with multiple importance sampling
 * against BRDF sampling (cook_torrance_sample_hits, cook_torrance_pdf_hits), and Russian
 * roulette. Every call takes the shading points of a whole pass, whatever their materials. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>

#include "demo.h"
#include "timing.h"


/* The power heuristic of multiple importance sampling (Veach 1997), for one sample of each. */
static float power_heuristic(float pdf, float other) {
    float a = pdf * pdf, b = other * other;
    return a + b > 0.0f ? a / (a + b) : 0.0f;
}

/* A direction about n, cosine-weighted, and its density cos/pi. */
static vec3 cosine_about(vec3 n, rng *r, float *pdf) {
    vec3 t = fabsf(n.x) > 0.5f ? v3(0.0f, 1.0f, 0.0f) : v3(1.0f, 0.0f, 0.0f);
    vec3 a = normalize(cross(n, t)), b = cross(n, a);
    float u1 = rng_float(r), u2 = rng_float(r), radius = sqrtf(u1), phi = 2.0f * CT_PI * u2;
    float z = sqrtf(fmaxf(0.0f, 1.0f - u1));
    *pdf = z / CT_PI;
    return add(add(scale(a, radius * cosf(phi)), scale(b, radius * sinf(phi))), scale(n, z));
}

/* Path tracing, next-event estimation of the sky: a cosine-weighted direction per hit, a shadow
 * ray, and the unoccluded ones shaded in one batch, weighted by MIS against BRDF sampling. */
int path_sample_sky(render_job *job, tile_state *t, int count, rng *rngs) {
    const scene *s = job->s;
    cook_torrance_hits hits = hits_of(t->batch, NULL);
    size_t batch = 0;
    double t0 = now();
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        float pdf;
        vec3 n = t->hit[i].n, d = cosine_about(n, &rngs[i], &pdf);
        ++t->shadow_rays;
        if (pdf <= 0.0f || ray_blocked(s->scene, add(t->hit_p[i], scale(n, 1e-3f)), d, INFINITY)) continue;
        t->batch[batch] = t->hit[i];
        t->batch[batch].l = d;
        t->batch_slot[batch] = (uint32_t)i;
        t->sky_pdf[batch] = pdf;
        ++batch;
    }
    double t1 = now();
    t->embree_seconds += t1 - t0;
    if (!ok(cook_torrance_eval_hits(s->materials, s->material_count, &hits, t->batch_out, batch)) ||
        !ok(cook_torrance_pdf_hits(s->materials, s->material_count, &hits, t->batch_pdf, batch)))
        return 0;
    t->evaluations += batch;
    for (size_t b = 0; b < batch; ++b) {
        uint32_t i = t->batch_slot[b];
        float w = power_heuristic(t->sky_pdf[b], t->batch_pdf[b]) / t->sky_pdf[b];
        rgb c = rgb_mul(rgb_scale(t->batch_out[b], w), sky(s, t->batch[b].l));
        t->radiance[i] = rgb_add(t->radiance[i], rgb_mul(t->throughput[i], c));
    }
    t->shading_seconds += now() - t1;
    return 1;
}

/* Path tracing, the next segment: every live hit sampled in one cook_torrance_sample_hits call
 * (the materials mixed, the brushed ones in their tangent frames); then Russian roulette after
 * the second bounce. */
int path_sample_brdf(render_job *job, tile_state *t, int count, rng *rngs, int depth) {
    const scene *s = job->s;
    cook_torrance_hits hits = hits_of(t->batch, t->batch_u);
    double t0 = now();
    size_t batch = 0;
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        t->batch[batch] = t->hit[i];
        for (int k = 0; k < 3; ++k) t->batch_u[3 * batch + (size_t)k] = rng_float(&rngs[i]);
        t->batch_slot[batch++] = (uint32_t)i;
    }
    if (!ok(cook_torrance_sample_hits(s->materials, s->material_count, &hits, t->batch_samples, batch)))
        return 0;
    for (size_t b = 0; b < batch; ++b) {
        uint32_t i = t->batch_slot[b];
        const cook_torrance_sample_result *r = &t->batch_samples[b];
        vec3 n = t->hit[i].n;
        rgb w = rgb_mul(t->throughput[i], r->weight);
        int alive = r->pdf > 0.0f && rgb_max(w) > 0.0f;
        if (alive && depth >= 2) {
            float q = fminf(0.95f, rgb_max(w));
            alive = rng_float(&rngs[i]) < q;
            w = rgb_scale(w, 1.0f / q);
        }
        t->alive[i] = alive;
        if (!alive) continue;
        t->throughput[i] = w;
        t->origin[i] = add(t->hit_p[i], scale(n, 1e-3f));
        t->dir[i] = r->l;
        t->miss_weight[i] = power_heuristic(r->pdf, fmaxf(0.0f, dot(n, r->l)) / CT_PI);
        ++t->bounce_rays;
    }
    t->shading_seconds += now() - t0;
    return 1;
}
