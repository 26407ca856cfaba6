/* render.c — tiles spread over threads; within a tile, passes of one sample per pixel: trace,
 * shade with the point lights in one cook_torrance_eval_hits call per light, then continue the
 * paths the way the chosen renderer does (direct.c or path.c). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE__) || defined(_M_X64)
#  include <pmmintrin.h>
#  include <xmmintrin.h>
#endif

#include "demo.h"
#include "timing.h"

static void report(render_job *job) {
    double t = now();
    if (t - job->start > 1.0 && t - job->last_report > 0.5) {
        fprintf(stderr, "\r" DEMO ": rendering %3d%%", 100 * job->tiles_done / job->tiles);
        job->last_report = t;
    }
}


static void trace(render_job *job, tile_state *t, int count) {
    const scene *s = job->s;
    double t0 = now();
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        struct RTCRayHit rh;
        if (!ray_hit(s->scene, t->origin[i], t->dir[i], 1e-3f, &rh)) {
            rgb seen = rgb_scale(sky(s, t->dir[i]), t->miss_weight[i]);
            t->radiance[i] = rgb_add(t->radiance[i], rgb_mul(t->throughput[i], seen));
            t->alive[i] = 0;
            continue;
        }
        vec3 p = add(t->origin[i], scale(t->dir[i], rh.ray.tfar));
        /* Ng is unnormalized and in object space; the mesh is shaded with its smooth normals. */
        vec3 n = normalize(v3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
        if (rh.hit.geomID == s->mesh_geom) {
            const float *a = s->mesh_normals + 9 * rh.hit.primID;
            float u = rh.hit.u, w = rh.hit.v, c = 1.0f - u - w;
            vec3 sn = v3(c * a[0] + u * a[3] + w * a[6], c * a[1] + u * a[4] + w * a[7], c * a[2] + u * a[5] + w * a[8]);
            if (dot(sn, sn) > 0.0f) n = normalize(sn);
        }
        vec3 v = scale(t->dir[i], -1.0f);
        if (dot(n, v) < 0.0f) n = scale(n, -1.0f); /* seen from behind (thin ground, meshes) */
        t->hit_p[i] = p;
        surface_at(s, rh.hit.geomID, rh.hit.primID, p, n, &t->hit[i]);
        t->hit[i].n = n;
        t->hit[i].v = v;
    }
    t->embree_seconds += now() - t0;
}

/* One stream per field, all with the records' stride: the renderer's own layout, not copied. */
cook_torrance_hits hits_of(const shading_point *points, const float *u) {
    const size_t stride = sizeof *points;
    cook_torrance_hits h;
    memset(&h, 0, sizeof h);
    h.n.data = &points->n;                      h.n.stride = stride;
    h.t.data = &points->t;                      h.t.stride = stride;
    h.l.data = &points->l;                      h.l.stride = stride;
    h.v.data = &points->v;                      h.v.stride = stride;
    h.material_id.data = &points->material;     h.material_id.stride = stride;
    h.roughness.data = &points->roughness;      h.roughness.stride = stride;
    h.roughness_y.data = &points->roughness_y;  h.roughness_y.stride = stride;
    h.diffuse.data = &points->diffuse;          h.diffuse.stride = stride;
    h.u.data = u;                               h.u.stride = 3 * sizeof(float);
    return h;
}


int shade_lights(render_job *job, tile_state *t, int count) {
    const scene *s = job->s;
    cook_torrance_hits hits = hits_of(t->batch, NULL);
    for (unsigned k = 0; k < s->light_count; ++k) {
        const light *lt = &s->lights[k];
        size_t batch = 0;
        double t0 = now();
        for (int i = 0; i < count; ++i) {
            if (!t->alive[i]) continue;
            vec3 to_light = sub(lt->position, t->hit_p[i]);
            float dist2 = dot(to_light, to_light), dist = sqrtf(dist2);
            vec3 l = scale(to_light, 1.0f / dist);
            if (dot(l, t->hit[i].n) <= 0.0f) continue;
            ++t->shadow_rays;
            if (ray_blocked(s->scene, add(t->hit_p[i], scale(t->hit[i].n, 1e-3f)), l, dist)) continue;
            t->batch[batch] = t->hit[i];
            t->batch[batch].l = l;
            t->batch_slot[batch] = (uint32_t)i;
            t->batch_scale[batch] = rgb_scale(lt->intensity, 1.0f / dist2);
            ++batch;
        }
        double t1 = now();
        t->embree_seconds += t1 - t0;
        cook_torrance_status st = cook_torrance_eval_hits(s->materials, s->material_count, &hits, t->batch_out, batch);
        t->shading_seconds += now() - t1;
        t->evaluations += batch;
        if (!ok(st)) return 0;
        for (size_t b = 0; b < batch; ++b) {
            uint32_t i = t->batch_slot[b];
            rgb c = rgb_mul(t->batch_out[b], t->batch_scale[b]);
            t->radiance[i] = rgb_add(t->radiance[i], rgb_mul(t->throughput[i], c));
        }
    }
    return 1;
}

static int render_tile(render_job *job, tile_state *t, int tile) {
    const options *o = job->o;
    int tiles_x = (o->width + TILE - 1) / TILE;
    int x0 = (tile % tiles_x) * TILE, y0 = (tile / tiles_x) * TILE;
    int w = o->width - x0 < TILE ? o->width - x0 : TILE, h = o->height - y0 < TILE ? o->height - y0 : TILE;
    int count = w * h;
    int strata = (int)sqrtf((float)o->spp);
    rgb sum[TILE_PIXELS];
    rng rngs[TILE_PIXELS];
    memset(sum, 0, sizeof sum);
    for (int sample = 0; sample < o->spp; ++sample) {
        for (int i = 0; i < count; ++i) {
            int px = x0 + i % w, py = y0 + i / w;
            rngs[i] = rng_seed((uint32_t)(py * o->width + px), (uint32_t)sample);
            /* Stratified: the first strata² samples jitter within a strata × strata grid. */
            float sx, sy;
            if (sample < strata * strata) {
                sx = ((float)(sample % strata) + rng_float(&rngs[i])) / (float)strata;
                sy = ((float)(sample / strata) + rng_float(&rngs[i])) / (float)strata;
            } else {
                sx = rng_float(&rngs[i]);
                sy = rng_float(&rngs[i]);
            }
            t->origin[i] = job->cam.eye;
            t->dir[i] = camera_ray(&job->cam, o, (float)px + sx, (float)py + sy);
            t->throughput[i] = rgb3(1.0f, 1.0f, 1.0f);
            t->radiance[i] = rgb3(0.0f, 0.0f, 0.0f);
            t->miss_weight[i] = 1.0f;
            t->alive[i] = 1;
        }
        t->primary_rays += (unsigned long long)count;
        for (int depth = 0; depth <= o->bounces; ++depth) {
            trace(job, t, count);
            if (!o->path) direct_ambient(job, t, count);
            if (!shade_lights(job, t, count)) return 0;
            if (o->path && !path_sample_sky(job, t, count, rngs)) return 0;
            if (depth < o->bounces && !(o->path ? path_sample_brdf(job, t, count, rngs, depth)
                                                : direct_bounce(job, t, count, rngs)))
                return 0;
            if (depth == o->bounces)
                for (int i = 0; i < count; ++i) t->alive[i] = 0;
        }
        for (int i = 0; i < count; ++i) sum[i] = rgb_add(sum[i], t->radiance[i]);
    }
    for (int i = 0; i < count; ++i) {
        float *px = job->image + 3 * ((size_t)(y0 + i / w) * (size_t)o->width + (size_t)(x0 + i % w));
        rgb c = rgb_scale(sum[i], 1.0f / (float)o->spp);
        px[0] = c.r; px[1] = c.g; px[2] = c.b;
    }
    return 1;
}

static void *render_thread(void *arg) {
    render_job *job = arg;
#if defined(__SSE__) || defined(_M_X64)
    /* Embree recommends flush-to-zero and denormals-are-zero in every thread that traces. */
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#endif
    tile_state *t = calloc(1, sizeof *t);
    int ok = t != NULL;
    for (;;) {
        pthread_mutex_lock(&job->lock);
        int tile = ok && !job->failed ? job->next_tile++ : job->tiles;
        report(job);
        pthread_mutex_unlock(&job->lock);
        if (tile >= job->tiles) break;
        ok = render_tile(job, t, tile);
        pthread_mutex_lock(&job->lock);
        ++job->tiles_done;
        pthread_mutex_unlock(&job->lock);
    }
    pthread_mutex_lock(&job->lock);
    if (!ok) job->failed = 1;
    if (t) {
        job->primary_rays += t->primary_rays;
        job->shadow_rays += t->shadow_rays;
        job->bounce_rays += t->bounce_rays;
        job->evaluations += t->evaluations;
        job->embree_seconds += t->embree_seconds;
        job->shading_seconds += t->shading_seconds;
    }
    pthread_mutex_unlock(&job->lock);
    free(t);
    return NULL;
}

int render(render_job *job) {
    const options *o = job->o;
    job->tiles = ((o->width + TILE - 1) / TILE) * ((o->height + TILE - 1) / TILE);
    pthread_t *threads = malloc((size_t)o->threads * sizeof *threads);
    if (!threads || pthread_mutex_init(&job->lock, NULL)) {
        fprintf(stderr, DEMO ": out of memory\n");
        free(threads);
        return 0;
    }
    job->start = job->last_report = now();
    int started = 0;
    for (; started < o->threads; ++started)
        if (pthread_create(&threads[started], NULL, render_thread, job)) break;
    if (started == 0) job->failed = 1;
    for (int i = 0; i < started; ++i) pthread_join(threads[i], NULL);
    job->wall_seconds = now() - job->start;
    pthread_mutex_destroy(&job->lock);
    free(threads);
    if (job->wall_seconds > 1.0) fprintf(stderr, "\r" DEMO ": rendering 100%%\n");
    return !job->failed;
}
