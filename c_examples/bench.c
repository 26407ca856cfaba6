/* bench.c — throughput of cook_torrance through its C ABI, as a C renderer sees it.
 *
 * For each material and entry point it times batches of 256, 4096 and 4M elements on one
 * thread (and 4096 on two threads, each with its own batch), takes the median of at least 5
 * repetitions after a warm-up, and prints M evaluations/s with the ratio to a plain scalar C
 * implementation of the lecture's formulas compiled into this program. The 4M lines also give
 * GB/s, next to a memcpy bandwidth measured in the same run.
 *
 * Then it races the library against two peers on three input sets (4096 elements, one
 * thread): the plain C above and a branch-free SoA loop of the default material compiled with
 * `gcc -O3 -march=native -ffast-math` (bench_peer.c), on uniform hemisphere directions,
 * directions near the normal (cos θ >= 0.9, where the fast-math loop is fastest) and random
 * frames (normal, light and view uniform on the sphere: three quarters of the elements do not
 * reflect). The results are written as JSON.
 *
 * Build and run:  make bench   (writes target/bench.json; `bench FILE quick` times only the
 *                               4096-element, one-thread lines)
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_peer.h"
#include "check.h"
#include "cook_torrance.h"
#include "rng.h"
#include "timing.h"
#include "vec.h"

enum { REPS = 7, BIG = 4 * 1024 * 1024, MATERIALS = 8 };

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, (size_t)n, sizeof *v, by_value);
    return v[n / 2];
}

/* Ends the program when a cook_torrance call made for `what` failed. */
static void die(const char *what, cook_torrance_status s) {
    fprintf(stderr, "bench: %s: %s\n", what, cook_torrance_status_str(s));
    check("bench", s);
    exit(EXIT_FAILURE);
}

/* ---- The lecture's formulas, written plainly as a user would from the slides. ---------- */

/* Cook-Torrance, physical form: Beckmann D, V-cavity G, dielectric F, Lambert. */
static cook_torrance_rgb plain_eval(const cook_torrance_material *m, cook_torrance_vec3 n,
                                    cook_torrance_vec3 l, cook_torrance_vec3 v) {
    cook_torrance_rgb out = {0.0f, 0.0f, 0.0f};
    n = normalize(n); l = normalize(l); v = normalize(v);
    float nl = dot(n, l), nv = dot(n, v);
    if (nl <= 0.0f || nv <= 0.0f) return out;
    cook_torrance_vec3 h = {l.x + v.x, l.y + v.y, l.z + v.z};
    h = normalize(h);
    float nh = dot(n, h), vh = dot(v, h);
    float m2 = m->roughness * m->roughness;
    float nh2 = nh * nh;
    float d = expf((nh2 - 1.0f) / (m2 * nh2)) / (CT_PI * m2 * nh2 * nh2);
    float g = fminf(1.0f, fminf(2.0f * nh * nv / vh, 2.0f * nh * nl / vh));
    float eta = m->eta.r, c = vh;
    float gg = sqrtf(eta * eta + c * c - 1.0f);
    float a = (gg - c) / (gg + c), b = (c * (gg + c) - 1.0f) / (c * (gg - c) + 1.0f);
    float f = 0.5f * a * a * (1.0f + b * b);
    float spec = f * d * g / (4.0f * nv);
    out.r = m->diffuse.r * nl / CT_PI + m->specular.r * spec;
    out.g = m->diffuse.g * nl / CT_PI + m->specular.g * spec;
    out.b = m->diffuse.b * nl / CT_PI + m->specular.b * spec;
    return out;
}

/* ---- Inputs. --------------------------------------------------------------------------- */

typedef struct {
    cook_torrance_vec3 *n, *l, *v;
    float *nx, *ny, *nz, *lx, *ly, *lz, *vx, *vy, *vz;
    cook_torrance_rgb *out;
    float *r, *g, *b;
    uint32_t *random_ids, *sorted_ids;
    float *u; /* 3 per element, for sampling */
    cook_torrance_sample_result *samples;
    /* Shading points (ABI 2): tangents, per-hit parameters (a texture's), and the same data
       as a renderer's hit records. */
    cook_torrance_vec3 *t;
    float *rough, *rough_zero, *rough_y;
    cook_torrance_rgb *kd, *ks;
    struct hit_record *records;
} batch;

/* A renderer's hit record: the eval_hits streams point into it with stride sizeof(hit_record). */
typedef struct hit_record {
    cook_torrance_vec3 n, l, v;
    float roughness, roughness_y;
    cook_torrance_rgb diffuse, specular;
    uint32_t primitive;
} hit_record;

static rng inputs = {0x9E3779B97F4A7C15ULL};
static float uniform(void) { return rng_float(&inputs); }

/* A direction with z uniform in [z0, 1]: the upper hemisphere above z0. */
static cook_torrance_vec3 above(float z0) {
    float z = z0 + (1.0f - z0) * uniform(), phi = 2.0f * CT_PI * uniform(), r = sqrtf(1.0f - z * z);
    cook_torrance_vec3 w = {r * cosf(phi), r * sinf(phi), z};
    return w;
}

/* The input sets: n = z with l, v on the hemisphere (cos θ >= 0.05) or near the normal
   (cos θ >= 0.9); or random frames, n, l and v uniform on the sphere. */
typedef enum { HEMISPHERE, NEAR_NORMAL, RANDOM_FRAMES, INPUT_SETS } input_set;
static const char *const input_names[] = {"hemisphere", "near normal", "random frames"};

static cook_torrance_vec3 direction(input_set set) {
    switch (set) {
    case NEAR_NORMAL: return above(0.9f);
    case RANDOM_FRAMES: return above(-1.0f);
    default: return above(0.05f);
    }
}

static void *checked_malloc(size_t bytes) {
    void *p = malloc(bytes);
    if (!p) { fprintf(stderr, "bench: out of memory\n"); exit(EXIT_FAILURE); }
    return p;
}

static batch make_batch(size_t count, input_set set) {
    batch b;
    b.n = checked_malloc(count * sizeof *b.n); b.l = checked_malloc(count * sizeof *b.l);
    b.v = checked_malloc(count * sizeof *b.v); b.out = checked_malloc(count * sizeof *b.out);
    float **soa[12] = {&b.nx, &b.ny, &b.nz, &b.lx, &b.ly, &b.lz, &b.vx, &b.vy, &b.vz, &b.r, &b.g, &b.b};
    for (int k = 0; k < 12; ++k) *soa[k] = checked_malloc(count * sizeof(float));
    b.random_ids = checked_malloc(count * sizeof(uint32_t));
    b.sorted_ids = checked_malloc(count * sizeof(uint32_t));
    b.u = checked_malloc(3 * count * sizeof(float));
    b.samples = checked_malloc(count * sizeof *b.samples);
    b.t = checked_malloc(count * sizeof *b.t);
    b.rough = checked_malloc(count * sizeof(float));
    b.rough_zero = checked_malloc(count * sizeof(float));
    b.rough_y = checked_malloc(count * sizeof(float));
    b.kd = checked_malloc(count * sizeof *b.kd);
    b.ks = checked_malloc(count * sizeof *b.ks);
    b.records = checked_malloc(count * sizeof *b.records);
    for (size_t i = 0; i < 3 * count; ++i) b.u[i] = uniform();
    for (size_t i = 0; i < count; ++i) {
        cook_torrance_vec3 z = {0.0f, 0.0f, 1.0f};
        cook_torrance_vec3 n = set == RANDOM_FRAMES ? above(-1.0f) : z;
        b.n[i] = n; b.l[i] = direction(set); b.v[i] = direction(set);
        b.nx[i] = n.x; b.ny[i] = n.y; b.nz[i] = n.z;
        b.lx[i] = b.l[i].x; b.ly[i] = b.l[i].y; b.lz[i] = b.l[i].z;
        b.vx[i] = b.v[i].x; b.vy[i] = b.v[i].y; b.vz[i] = b.v[i].z;
        b.random_ids[i] = (uint32_t)(uniform() * MATERIALS) % MATERIALS;
        cook_torrance_vec3 t = {1.0f, 0.3f * uniform(), 0.2f};
        b.t[i] = t;
        b.rough[i] = 0.1f + 0.4f * uniform();
        b.rough_zero[i] = 0.0f;
        b.rough_y[i] = 0.1f + 0.4f * uniform();
        cook_torrance_rgb kd = {0.5f * uniform(), 0.5f * uniform(), 0.5f * uniform()};
        cook_torrance_rgb ks = {0.5f + 0.5f * uniform(), 0.5f + 0.5f * uniform(), 1.0f};
        b.kd[i] = kd;
        b.ks[i] = ks;
        hit_record r = {b.n[i], b.l[i], b.v[i], b.rough[i], 0.0f, kd, ks, (uint32_t)i};
        b.records[i] = r;
    }
    return b;
}

/* Sorted ids for a job of `count` elements: each of the MATERIALS ids on one run of count/MATERIALS
   (the order in which UNIFORM_MIX evaluates them). */
static void sort_ids_for(batch *b, size_t count) {
    for (size_t i = 0; i < count; ++i) b->sorted_ids[i] = (uint32_t)(i * MATERIALS / count);
}

static void free_batch(batch *b) {
    free(b->n); free(b->l); free(b->v); free(b->out);
    float *soa[12] = {b->nx, b->ny, b->nz, b->lx, b->ly, b->lz, b->vx, b->vy, b->vz, b->r, b->g, b->b};
    for (int k = 0; k < 12; ++k) free(soa[k]);
    free(b->random_ids); free(b->sorted_ids); free(b->u); free(b->samples);
    free(b->t); free(b->rough); free(b->rough_zero); free(b->rough_y); free(b->kd); free(b->ks);
    free(b->records);
}

/* The stream of `count` values at `data`, `stride` bytes apart. */
static cook_torrance_stream stream(const void *data, size_t stride) {
    cook_torrance_stream s = {data, stride};
    return s;
}

/* The eval_hits inputs of an entry: textured separate arrays, the same as hit records,
   anisotropic (tangents, roughness along the bitangent), or material ids `ids` (not NULL). */
static cook_torrance_hits hits_of(const batch *b, int records, int anisotropic, const uint32_t *ids) {
    cook_torrance_hits h;
    memset(&h, 0, sizeof h);
    if (records) {
        const hit_record *r = b->records;
        size_t s = sizeof *r;
        h.n = stream(&r->n, s); h.l = stream(&r->l, s); h.v = stream(&r->v, s);
        h.roughness = stream(&r->roughness, s); h.roughness_y = stream(&r->roughness_y, s);
        h.diffuse = stream(&r->diffuse, s); h.specular = stream(&r->specular, s);
        return h;
    }
    h.n = stream(b->n, sizeof *b->n); h.l = stream(b->l, sizeof *b->l); h.v = stream(b->v, sizeof *b->v);
    h.u = stream(b->u, 3 * sizeof(float));
    if (ids) {
        h.material_id = stream(ids, sizeof(uint32_t));
        return h;
    }
    h.roughness = stream(b->rough, sizeof(float));
    h.roughness_y = stream(anisotropic ? b->rough_y : b->rough_zero, sizeof(float));
    h.diffuse = stream(b->kd, sizeof *b->kd); h.specular = stream(b->ks, sizeof *b->ks);
    if (anisotropic) h.t = stream(b->t, sizeof *b->t);
    return h;
}

/* ---- What is timed. -------------------------------------------------------------------- */

typedef enum { PER_CALL, AOS, SOA, INDEXED_RANDOM, INDEXED_SORTED, UNIFORM_MIX, PLAIN_C, FAST_MATH_C, SAMPLE_CALL, SAMPLE_BATCH,
               HITS_ARRAYS, HITS_RECORDS, HITS_ANISOTROPIC, HITS_IDS, HITS_SORTED_IDS, SAMPLE_HITS } entry;
static const char *const entry_names[] = {"per-call eval", "batch AoS", "batch SoA", "indexed, random ids",
                                          "indexed, sorted ids", "AoS, 1 batch per id", "plain C",
                                          "fast-math C (SoA)", "per-call sample", "sample batch",
                                          "hits, textured arrays", "hits, textured records", "hits, anisotropic",
                                          "hits, random ids", "hits, sorted ids", "sample hits"};

typedef struct {
    const cook_torrance_material *m;
    const cook_torrance_material *materials;
    entry e;
    batch *b;
    size_t count;
} job;

static void run_once(const job *j) {
    const batch *b = j->b;
    cook_torrance_status s = COOK_TORRANCE_STATUS_OK;
    switch (j->e) {
    case PER_CALL:
        for (size_t i = 0; i < j->count && s == COOK_TORRANCE_STATUS_OK; ++i)
            s = cook_torrance_eval(j->m, b->n[i], b->l[i], b->v[i], &b->out[i]);
        break;
    case AOS: s = cook_torrance_eval_batch(j->m, b->n, b->l, b->v, b->out, j->count); break;
    case SOA: {
        cook_torrance_vec3_soa n = {b->nx, b->ny, b->nz}, l = {b->lx, b->ly, b->lz}, v = {b->vx, b->vy, b->vz};
        cook_torrance_rgb_soa o = {b->r, b->g, b->b};
        s = cook_torrance_eval_batch_soa(j->m, n, l, v, o, j->count);
        break;
    }
    case INDEXED_RANDOM:
    case INDEXED_SORTED:
        s = cook_torrance_eval_batch_indexed(j->materials, MATERIALS, j->e == INDEXED_RANDOM ? b->random_ids : b->sorted_ids,
                                             b->n, b->l, b->v, b->out, j->count);
        break;
    case UNIFORM_MIX: /* the reference of the indexed entries: the same 8 materials, each as a uniform AoS batch */
        for (size_t k = 0, per = j->count / MATERIALS; k < MATERIALS && s == COOK_TORRANCE_STATUS_OK; ++k)
            s = cook_torrance_eval_batch(&j->materials[k], b->n + k * per, b->l + k * per, b->v + k * per,
                                         b->out + k * per, per);
        break;
    case SAMPLE_CALL:
        for (size_t i = 0; i < j->count && s == COOK_TORRANCE_STATUS_OK; ++i)
            s = cook_torrance_sample(j->m, b->n[i], b->v[i], b->u[3 * i], b->u[3 * i + 1], b->u[3 * i + 2], &b->samples[i]);
        break;
    case SAMPLE_BATCH: s = cook_torrance_sample_batch(j->m, b->n, b->v, b->u, b->samples, j->count); break;
    case HITS_ARRAYS:
    case HITS_RECORDS:
    case HITS_ANISOTROPIC: {
        cook_torrance_hits h = hits_of(b, j->e == HITS_RECORDS, j->e == HITS_ANISOTROPIC, NULL);
        s = cook_torrance_eval_hits(j->m, 1, &h, b->out, j->count);
        break;
    }
    case HITS_IDS:
    case HITS_SORTED_IDS: {
        cook_torrance_hits h = hits_of(b, 0, 0, j->e == HITS_IDS ? b->random_ids : b->sorted_ids);
        s = cook_torrance_eval_hits(j->materials, MATERIALS, &h, b->out, j->count);
        break;
    }
    case SAMPLE_HITS: {
        cook_torrance_hits h = hits_of(b, 0, 0, NULL);
        h.l.data = NULL;
        s = cook_torrance_sample_hits(j->m, 1, &h, b->samples, j->count);
        break;
    }
    case PLAIN_C:
        for (size_t i = 0; i < j->count; ++i) b->out[i] = plain_eval(j->m, b->n[i], b->l[i], b->v[i]);
        break;
    case FAST_MATH_C: {
        const cook_torrance_material *m = j->m;
        bench_peer_material p = {m->roughness, m->eta.r, {m->diffuse.r, m->diffuse.g, m->diffuse.b},
                                 {m->specular.r, m->specular.g, m->specular.b}};
        bench_peer_eval_soa(&p, b->nx, b->ny, b->nz, b->lx, b->ly, b->lz, b->vx, b->vy, b->vz, b->r, b->g, b->b,
                            j->count);
        break;
    }
    }
    if (s != COOK_TORRANCE_STATUS_OK) die(entry_names[j->e], s);
}

/* Repeats the job until at least `seconds` have passed and returns evaluations per second. */
static double rate(const job *j, double seconds) {
    size_t done = 0;
    double t0 = now(), t;
    do {
        run_once(j);
        done += j->count;
        t = now();
    } while (t - t0 < seconds);
    return (double)done / (t - t0);
}

typedef struct { job j; double result; pthread_barrier_t *start; } thread_arg;

static void *thread_main(void *p) {
    thread_arg *a = p;
    pthread_barrier_wait(a->start);
    a->result = rate(&a->j, 0.15);
    return NULL;
}

/* Median over REPS of the rate of `threads` threads, each on its own batch, summed. */
static double measure(const job *proto, batch *batches, int threads) {
    double samples[REPS];
    job warm = *proto;
    rate(&warm, 0.05);
    for (int r = 0; r < REPS; ++r) {
        if (threads == 1) {
            samples[r] = rate(proto, 0.15);
            continue;
        }
        pthread_t t[2];
        thread_arg args[2];
        pthread_barrier_t start;
        pthread_barrier_init(&start, NULL, (unsigned)threads);
        for (int k = 0; k < threads; ++k) {
            args[k].j = *proto;
            args[k].j.b = &batches[k];
            args[k].start = &start;
            pthread_create(&t[k], NULL, thread_main, &args[k]);
        }
        samples[r] = 0.0;
        for (int k = 0; k < threads; ++k) {
            pthread_join(t[k], NULL);
            samples[r] += args[k].result;
        }
        pthread_barrier_destroy(&start);
    }
    return median(samples, REPS);
}

/* The medians over REPS rounds of the rates of `count` jobs on one thread, each round timing
   every job once in turn: a slow moment of a shared machine then slows every job of a round
   alike, and the ratios of the medians stay meaningful. */
enum { MAX_TOGETHER = 32 };
static void measure_together(const job *jobs, int count, double *rates) {
    double samples[MAX_TOGETHER][REPS];
    if (count > MAX_TOGETHER) {
        fprintf(stderr, "bench: %d jobs measured together, at most %d\n", count, MAX_TOGETHER);
        exit(EXIT_FAILURE);
    }
    for (int k = 0; k < count; ++k) rate(&jobs[k], 0.02);
    for (int r = 0; r < REPS; ++r)
        for (int k = 0; k < count; ++k) samples[k][r] = rate(&jobs[k], 0.05);
    for (int k = 0; k < count; ++k) rates[k] = median(samples[k], REPS);
}

static double memcpy_bandwidth(size_t bytes) {
    char *a = checked_malloc(bytes), *b = checked_malloc(bytes);
    double samples[REPS];
    memset(a, 1, bytes);
    memcpy(b, a, bytes);
    for (int r = 0; r < REPS; ++r) {
        double t0 = now();
        memcpy(b, a, bytes);
        samples[r] = 2.0 * (double)bytes / (now() - t0) * 1e-9; /* read + write */
    }
    volatile char sink = b[bytes / 2];
    (void)sink;
    free(a);
    free(b);
    return median(samples, REPS);
}

static void cpu_model(char *out, size_t len) {
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[512];
    snprintf(out, len, "unknown");
    while (f && fgets(line, sizeof line, f)) {
        if (!strncmp(line, "model name", 10)) {
            char *p = strchr(line, ':');
            if (p) {
                p += 2;
                p[strcspn(p, "\n")] = 0;
                snprintf(out, len, "%s", p);
            }
            break;
        }
    }
    if (f) fclose(f);
}

int main(int argc, char **argv) {
    const char *json_path = argc > 1 ? argv[1] : "bench.json";
    /* "quick": 4096 elements on one thread only, for a fast look. */
    int quick = argc > 2 && !strcmp(argv[2], "quick");
    cook_torrance_material def, gold, ggx, mixed[MATERIALS];
    cook_torrance_status s;
    if ((s = cook_torrance_material_default(&def)) != COOK_TORRANCE_STATUS_OK) die("default", s);
    if ((s = cook_torrance_material_preset("gold", &gold)) != COOK_TORRANCE_STATUS_OK) die("gold", s);
    ggx = def;
    ggx.distribution = COOK_TORRANCE_DISTRIBUTION_GGX;
    ggx.masking = COOK_TORRANCE_MASKING_SMITH;
    ggx.fresnel = COOK_TORRANCE_FRESNEL_SCHLICK;
    static const char *const presets[MATERIALS] = {"gold", "silver", "copper", "aluminium", "glass", "plastic", "iron", "diamond"};
    for (int k = 0; k < MATERIALS; ++k)
        if ((s = cook_torrance_material_preset(presets[k], &mixed[k])) != COOK_TORRANCE_STATUS_OK) die(presets[k], s);
    mixed[3].distribution = COOK_TORRANCE_DISTRIBUTION_GGX;
    mixed[5].masking = COOK_TORRANCE_MASKING_SMITH;

    char cpu[256];
    cpu_model(cpu, sizeof cpu);
    batch big = make_batch(BIG, HEMISPHERE), second = make_batch(BIG, HEMISPHERE);
    batch pair[2] = {big, second};
    double bandwidth = memcpy_bandwidth((size_t)BIG * 48);
    printf("cook_torrance %s, ISA %s, CPU %s\n", cook_torrance_version_string(), cook_torrance_isa_name(), cpu);
    printf("memcpy bandwidth %.2f GB/s (read + write, %d MiB)\n", bandwidth, BIG * 48 / (1 << 20));
    printf("%-34s %-20s %9s %7s %11s %8s\n", "material", "entry point", "elements", "threads", "M evals/s", "x plain");

    FILE *json = fopen(json_path, "w");
    if (!json) { perror(json_path); return EXIT_FAILURE; }
    fprintf(json, "{\n  \"isa\": \"%s\",\n  \"cpu\": \"%s\",\n  \"memcpy_gb_per_s\": %.3f,\n  \"results\": [\n",
            cook_torrance_isa_name(), cpu, bandwidth);

    struct { const char *name; const cook_torrance_material *m; } mats[] = {
        {"default (Beckmann, V-cavity, diel.)", &def}, {"gold (conductor, Smith)", &gold}, {"GGX + Smith + Schlick", &ggx}};
    static const size_t sizes[] = {256, 4096, BIG};
    int first = 1;
    for (size_t mi = 0; mi < sizeof mats / sizeof mats[0] + 1; ++mi) {
        int is_mixed = mi == sizeof mats / sizeof mats[0];
        const char *name = is_mixed ? "8 mixed materials (presets)" : mats[mi].name;
        const cook_torrance_material *m = is_mixed ? &mixed[0] : mats[mi].m;
        entry entries_single[] = {PER_CALL, AOS, SOA};
        entry entries_mixed[] = {UNIFORM_MIX, INDEXED_SORTED, INDEXED_RANDOM};
        entry *entries = is_mixed ? entries_mixed : entries_single;
        int n_entries = 3;
        for (size_t si = quick ? 1 : 0; si < (quick ? 2u : 3u); ++si) {
            /* The plain C baseline for this material and size, measured in this run. */
            job plain = {m, mixed, PLAIN_C, &big, sizes[si]};
            sort_ids_for(&pair[0], sizes[si]);
            sort_ids_for(&pair[1], sizes[si]);
            double base = measure(&plain, pair, 1);
            for (int ei = 0; ei < n_entries; ++ei) {
                for (int threads = 1; threads <= (quick ? 1 : 2); ++threads) {
                    if (threads == 2 && sizes[si] != 4096) continue;
                    if (entries[ei] == PER_CALL && sizes[si] == BIG) continue;
                    job j = {m, mixed, entries[ei], &big, sizes[si]};
                    double r = measure(&j, pair, threads);
                    char extra[64] = "";
                    if (sizes[si] == BIG)
                        snprintf(extra, sizeof extra, "  %.2f GB/s", r * 48.0 * 1e-9);
                    printf("%-34s %-20s %9zu %7d %11.1f %7.1fx%s\n", name, entry_names[entries[ei]], sizes[si],
                           threads, r * 1e-6, r / (base * threads), extra);
                    fprintf(json, "%s    {\"material\": \"%s\", \"entry\": \"%s\", \"elements\": %zu, \"threads\": %d, "
                                  "\"mevals_per_s\": %.3f, \"plain_c_mevals_per_s\": %.3f, \"gb_per_s\": %.3f}",
                            first ? "" : ",\n", name, entry_names[entries[ei]], sizes[si], threads, r * 1e-6,
                            base * 1e-6, r * 48.0 * 1e-9);
                    first = 0;
                }
            }
            printf("%-34s %-20s %9zu %7d %11.1f %7.1fx\n", name, "plain C (lecture)", sizes[si], 1, base * 1e-6, 1.0);
        }
    }
    /* The race on three input sets: the library against both peers, 4096 elements, one thread. */
    {
        struct { const char *name; const cook_torrance_material *m; entry e; } racers[] = {
            {"default", &def, AOS}, {"default", &def, SOA}, {"default", &def, PLAIN_C},
            {"default", &def, FAST_MATH_C}, {"gold", &gold, AOS}, {"gold", &gold, SOA},
            {"GGX + Smith + Schlick", &ggx, AOS}, {"GGX + Smith + Schlick", &ggx, SOA}};
        enum { RACERS = sizeof racers / sizeof racers[0] };
        double rates[INPUT_SETS][RACERS];
        printf("\n%-22s %-20s", "4096 elements, 1 thread", "M evals/s on");
        for (int set = 0; set < INPUT_SETS; ++set) printf(" %15s", input_names[set]);
        printf("\n");
        for (int set = 0; set < INPUT_SETS; ++set) {
            batch inputs = make_batch(4096, (input_set)set);
            job jobs[RACERS];
            for (int k = 0; k < RACERS; ++k) {
                job j = {racers[k].m, mixed, racers[k].e, &inputs, 4096};
                jobs[k] = j;
            }
            measure_together(jobs, RACERS, rates[set]);
            for (int k = 0; k < RACERS; ++k) {
                fprintf(json, ",\n    {\"material\": \"%s\", \"entry\": \"%s\", \"inputs\": \"%s\", "
                              "\"elements\": 4096, \"threads\": 1, \"mevals_per_s\": %.3f}",
                        racers[k].name, entry_names[racers[k].e], input_names[set], rates[set][k] * 1e-6);
            }
            free_batch(&inputs);
        }
        for (int k = 0; k < RACERS; ++k) {
            printf("%-22s %-20s", racers[k].name, entry_names[racers[k].e]);
            for (int set = 0; set < INPUT_SETS; ++set) printf(" %15.1f", rates[set][k] * 1e-6);
            printf("\n");
        }
        /* Our default-material batches over each peer, and each material's rate on random frames
           over its rate on the hemisphere. */
        for (int k = 0; k < 2; ++k)
            for (int peer = 2; peer <= 3; ++peer) {
                printf("%-22s %-20s", "ratio", entry_names[racers[k].e]);
                for (int set = 0; set < INPUT_SETS; ++set) printf(" %14.2fx", rates[set][k] / rates[set][peer]);
                printf("  over %s\n", entry_names[racers[peer].e]);
            }
        for (int k = 0; k < RACERS; ++k)
            if (racers[k].e == AOS || racers[k].e == SOA)
                printf("%-22s %-20s random frames / hemisphere %.2fx\n", racers[k].name, entry_names[racers[k].e],
                       rates[RANDOM_FRAMES][k] / rates[HEMISPHERE][k]);
    }
    /* Shading points (ABI 2), 4096 hits, one thread, measured together with their references:
       textured hits (every parameter streamed) against the uniform batch of the material, hit
       records against separate arrays, random and sorted ids against a uniform batch per
       material, and anisotropic hits against the same textured hits without tangents (and
       against the uniform isotropic batch, `over_batch`). */
    {
        cook_torrance_material ggx_smith = def;
        ggx_smith.masking = COOK_TORRANCE_MASKING_SMITH;
        ggx_smith.distribution = COOK_TORRANCE_DISTRIBUTION_GGX;
        cook_torrance_material beckmann_smith = def;
        beckmann_smith.masking = COOK_TORRANCE_MASKING_SMITH;
        struct { const char *name; const cook_torrance_material *m; entry e; } racers[] = {
            {"default", &def, AOS}, {"default", &def, HITS_ARRAYS}, {"default", &def, HITS_RECORDS},
            {"8 presets", &def, UNIFORM_MIX}, {"8 presets", &def, HITS_IDS}, {"8 presets", &def, HITS_SORTED_IDS},
            {"Beckmann + Smith", &beckmann_smith, AOS}, {"Beckmann + Smith", &beckmann_smith, HITS_ARRAYS},
            {"Beckmann + Smith", &beckmann_smith, HITS_ANISOTROPIC},
            {"GGX + Smith", &ggx_smith, AOS}, {"GGX + Smith", &ggx_smith, HITS_ARRAYS},
            {"GGX + Smith", &ggx_smith, HITS_ANISOTROPIC},
            {"Beckmann + Smith", &beckmann_smith, SAMPLE_HITS}, {"GGX + Smith", &ggx_smith, SAMPLE_HITS}};
        enum { RACERS = sizeof racers / sizeof racers[0] };
        double rates[RACERS];
        job jobs[RACERS];
        for (int k = 0; k < RACERS; ++k) {
            job j = {racers[k].m, mixed, racers[k].e, &big, 4096};
            jobs[k] = j;
        }
        sort_ids_for(&big, 4096);
        measure_together(jobs, RACERS, rates);
        printf("\n%-22s %-24s %11s %8s %14s\n", "shading points", "entry point", "M evals/s", "ratio",
               "over batch AoS");
        /* Each racer's reference (the entry it is compared with), and the uniform batch of its
           material. */
        static const int reference[] = {0, 0, 1, 3, 3, 3, 6, 6, 7, 9, 9, 10, 6, 9};
        static const int batch_of[] = {0, 0, 0, 3, 3, 3, 6, 6, 6, 9, 9, 9, 6, 9};
        for (int k = 0; k < RACERS; ++k) {
            double ratio = rates[k] / rates[reference[k]], over_batch = rates[k] / rates[batch_of[k]];
            printf("%-22s %-24s %11.1f %7.2fx %13.2fx\n", racers[k].name, entry_names[racers[k].e], rates[k] * 1e-6,
                   ratio, over_batch);
            fprintf(json, ",\n    {\"material\": \"%s\", \"entry\": \"%s\", \"elements\": 4096, \"threads\": 1, "
                          "\"mevals_per_s\": %.3f, \"over\": \"%s\", \"ratio\": %.3f, \"over_batch\": %.3f}",
                    racers[k].name, entry_names[racers[k].e], rates[k] * 1e-6, entry_names[racers[reference[k]].e],
                    ratio, over_batch);
        }
    }
    /* Energy compensation (ABI 2): SCALE and LOBE against NONE for the default and the gold
       materials, measured together, 4096 elements, one thread: the uniform batch, the hits API
       and the sampling batch. "time x" is this one's time over NONE's (NONE's rate over this
       one's): how many times longer the compensated material takes. */
    {
        static const char *const modes[] = {"NONE", "SCALE", "LOBE"};
        const cook_torrance_material *bases[] = {&def, &gold};
        static const char *const base_names[] = {"default", "gold"};
        static const entry centries[] = {AOS, HITS_ARRAYS, SAMPLE_BATCH};
        enum { MODES = 3, BASES = 2, CENTRIES = 3, CRACERS = MODES * BASES * CENTRIES };
        cook_torrance_material compensated[BASES][MODES];
        job jobs[CRACERS];
        double rates[CRACERS];
        for (int b = 0; b < BASES; ++b)
            for (int mode = 0; mode < MODES; ++mode) {
                compensated[b][mode] = *bases[b];
                compensated[b][mode].multiscatter = (uint32_t)mode;
                for (int e = 0; e < CENTRIES; ++e) {
                    job j = {&compensated[b][mode], mixed, centries[e], &big, 4096};
                    jobs[(b * MODES + mode) * CENTRIES + e] = j;
                }
            }
        measure_together(jobs, CRACERS, rates);
        printf("\n%-22s %-24s %11s %8s\n", "energy compensation", "entry point", "M evals/s", "time x");
        for (int b = 0; b < BASES; ++b)
            for (int mode = 0; mode < MODES; ++mode)
                for (int e = 0; e < CENTRIES; ++e) {
                    int k = (b * MODES + mode) * CENTRIES + e, none = b * MODES * CENTRIES + e;
                    char name[48];
                    snprintf(name, sizeof name, "%s, %s", base_names[b], modes[mode]);
                    printf("%-22s %-24s %11.1f %7.2fx\n", name, entry_names[centries[e]], rates[k] * 1e-6,
                           rates[none] / rates[k]);
                    fprintf(json, ",\n    {\"material\": \"%s\", \"multiscatter\": \"%s\", \"entry\": \"%s\", "
                                  "\"elements\": 4096, \"threads\": 1, \"mevals_per_s\": %.3f, "
                                  "\"time_over_none\": %.3f}",
                            base_names[b], modes[mode], entry_names[centries[e]], rates[k] * 1e-6,
                            rates[none] / rates[k]);
                }
    }
    /* Sampling throughput: Beckmann and GGX with Smith masking (visible normals). */
    {
        cook_torrance_material beckmann = def, ggx_smith = def;
        beckmann.masking = COOK_TORRANCE_MASKING_SMITH;
        ggx_smith.masking = COOK_TORRANCE_MASKING_SMITH;
        ggx_smith.distribution = COOK_TORRANCE_DISTRIBUTION_GGX;
        struct { const char *name; const cook_torrance_material *m; } smats[] = {
            {"Beckmann + Smith (sampling)", &beckmann}, {"GGX + Smith (sampling)", &ggx_smith}};
        entry sentries[] = {SAMPLE_CALL, SAMPLE_BATCH};
        for (int mi = 0; mi < 2; ++mi)
            for (int ei = 0; ei < 2; ++ei) {
                job j = {smats[mi].m, mixed, sentries[ei], &big, 4096};
                double r = measure(&j, pair, 1);
                printf("%-34s %-20s %9d %7d %11.1f\n", smats[mi].name, entry_names[sentries[ei]], 4096, 1, r * 1e-6);
                fprintf(json, ",\n    {\"material\": \"%s\", \"entry\": \"%s\", \"elements\": 4096, \"threads\": 1, "
                              "\"mevals_per_s\": %.3f}", smats[mi].name, entry_names[sentries[ei]], r * 1e-6);
            }
    }
    fprintf(json, "\n  ]\n}\n");
    fclose(json);
    free_batch(&big);
    free_batch(&second);
    printf("wrote %s\n", json_path);
    return EXIT_SUCCESS;
}
