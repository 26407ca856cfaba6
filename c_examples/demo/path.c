/* path.c — the path tracer: next-event estimation of the sky with multiple importance sampling
 * against BRDF sampling (cook_torrance_sample_batch, cook_torrance_pdf), and Russian
 * roulette. */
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
    size_t batch = 0;
    double t0 = now();
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        float pdf;
        vec3 d = cosine_about(t->hit_n[i], &rngs[i], &pdf);
        ++t->shadow_rays;
        if (pdf <= 0.0f || ray_blocked(s->scene, add(t->hit_p[i], scale(t->hit_n[i], 1e-3f)), d, INFINITY)) continue;
        t->batch_n[batch] = t->hit_n[i];
        t->batch_l[batch] = d;
        t->batch_v[batch] = t->hit_v[i];
        t->batch_ids[batch] = t->hit_material[i];
        t->batch_slot[batch] = (uint32_t)i;
        t->sky_pdf[batch] = pdf;
        ++batch;
    }
    double t1 = now();
    t->embree_seconds += t1 - t0;
    cook_torrance_status st = cook_torrance_eval_batch_indexed(s->materials, s->material_count, t->batch_ids,
                                                               t->batch_n, t->batch_l, t->batch_v, t->batch_out, batch);
    t->evaluations += batch;
    for (size_t b = 0; b < batch && st == COOK_TORRANCE_STATUS_OK; ++b) {
        uint32_t i = t->batch_slot[b];
        float brdf_pdf;
        st = cook_torrance_pdf(&s->materials[t->hit_material[i]], t->batch_n[b], t->batch_l[b], t->batch_v[b], &brdf_pdf);
        float w = power_heuristic(t->sky_pdf[b], brdf_pdf) / t->sky_pdf[b];
        rgb c = rgb_mul(rgb_scale(t->batch_out[b], w), sky(s, t->batch_l[b]));
        t->radiance[i] = rgb_add(t->radiance[i], rgb_mul(t->throughput[i], c));
    }
    t->shading_seconds += now() - t1;
    return ok(st);
}

/* Path tracing, the next segment: the hits of a pass grouped by material, each group sampled
 * in one cook_torrance_sample_batch call; then Russian roulette after the second bounce. */
int path_sample_brdf(render_job *job, tile_state *t, int count, rng *rngs, int depth) {
    const scene *s = job->s;
    double t0 = now();
    for (unsigned id = 0; id < s->material_count; ++id) {
        size_t batch = 0;
        for (int i = 0; i < count; ++i) {
            if (!t->alive[i] || t->hit_material[i] != id) continue;
            t->batch_n[batch] = t->hit_n[i];
            t->batch_v[batch] = t->hit_v[i];
            for (int k = 0; k < 3; ++k) t->batch_u[3 * batch + (size_t)k] = rng_float(&rngs[i]);
            t->batch_slot[batch++] = (uint32_t)i;
        }
        if (!batch) continue;
        if (!ok(cook_torrance_sample_batch(&s->materials[id], t->batch_n, t->batch_v, t->batch_u,
                                           t->batch_samples, batch)))
            return 0;
        for (size_t b = 0; b < batch; ++b) {
            uint32_t i = t->batch_slot[b];
            const cook_torrance_sample_result *r = &t->batch_samples[b];
            vec3 n = t->hit_n[i];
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
    }
    t->shading_seconds += now() - t0;
    return 1;
}
