/* How much of the calling thread's stack each evaluating function of the library uses.
 *
 * Each call runs in a thread of its own whose stack is a buffer of ours, filled with a pattern
 * first: after the thread ends, the bytes no longer holding the pattern are the deepest the
 * thread reached. A thread that calls nothing gives what the thread itself uses (its start,
 * and the thread-local storage the C library puts at the top of a given stack); each line
 * prints a function's use above that, after the thread's own:
 *
 *     thread <bytes>
 *     stack <function> <bytes>
 *
 * The calls are the heavy cases: 4096 elements, eight materials in random order (three of
 * them energy-compensated), every optional stream of the hits given. Exits 1 if a call fails. */
#define _POSIX_C_SOURCE 200112L
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cook_torrance.h"

#define COUNT 4096
#define MATERIALS 8
#define STACK_BYTES (1024 * 1024)
#define PATTERN 0xA5

static cook_torrance_material materials[MATERIALS];
static cook_torrance_vec3 n[COUNT], t[COUNT], l[COUNT], v[COUNT], diffuse[COUNT], specular[COUNT];
static float roughness[COUNT], roughness_y[COUNT], u[3 * COUNT], pdf[COUNT];
static uint32_t ids[COUNT];
static cook_torrance_rgb rgb[COUNT];
static cook_torrance_sample_result samples[COUNT];

static cook_torrance_stream stream(const void *data, size_t stride) {
    cook_torrance_stream s;
    memset(&s, 0, sizeof s);
    s.data = data;
    s.stride = stride;
    return s;
}

/* Every stream given: tangents, ids and the four parameters. */
static cook_torrance_hits all_streams(void) {
    cook_torrance_hits h;
    memset(&h, 0, sizeof h);
    h.n = stream(n, sizeof n[0]);
    h.t = stream(t, sizeof t[0]);
    h.l = stream(l, sizeof l[0]);
    h.v = stream(v, sizeof v[0]);
    h.u = stream(u, 3 * sizeof u[0]);
    h.material_id = stream(ids, sizeof ids[0]);
    h.roughness = stream(roughness, sizeof roughness[0]);
    h.roughness_y = stream(roughness_y, sizeof roughness_y[0]);
    h.diffuse = stream(diffuse, sizeof diffuse[0]);
    h.specular = stream(specular, sizeof specular[0]);
    return h;
}

typedef cook_torrance_status (*call)(void);

static cook_torrance_status nothing(void) { return COOK_TORRANCE_STATUS_OK; }

static cook_torrance_status eval(void) {
    return cook_torrance_eval(&materials[0], n[0], l[0], v[0], &rgb[0]);
}

static cook_torrance_status eval_batch(void) {
    return cook_torrance_eval_batch(&materials[0], n, l, v, rgb, COUNT);
}

static cook_torrance_status eval_batch_indexed(void) {
    return cook_torrance_eval_batch_indexed(materials, MATERIALS, ids, n, l, v, rgb, COUNT);
}

static cook_torrance_status sample_batch(void) {
    return cook_torrance_sample_batch(&materials[0], n, v, u, samples, COUNT);
}

static cook_torrance_status eval_hits(void) {
    cook_torrance_hits h = all_streams();
    return cook_torrance_eval_hits(materials, MATERIALS, &h, rgb, COUNT);
}

static cook_torrance_status pdf_hits(void) {
    cook_torrance_hits h = all_streams();
    return cook_torrance_pdf_hits(materials, MATERIALS, &h, pdf, COUNT);
}

static cook_torrance_status sample_hits(void) {
    cook_torrance_hits h = all_streams();
    return cook_torrance_sample_hits(materials, MATERIALS, &h, samples, COUNT);
}

/* A call and, once its thread ran it, what it returned and that thread's last error. */
typedef struct {
    call f;
    cook_torrance_status status;
    char message[256];
} job;

static void *run(void *arg) {
    job *j = arg;
    j->status = j->f();
    if (j->status != COOK_TORRANCE_STATUS_OK)
        cook_torrance_last_error(j->message, sizeof j->message);
    return NULL;
}

/* The bytes of the stack the thread running `f` reached, or 0 if the call failed. */
static size_t depth(call f, const char *name) {
    unsigned char *stack = NULL;
    if (posix_memalign((void **)&stack, 4096, STACK_BYTES) != 0) return 0;
    memset(stack, PATTERN, STACK_BYTES);
    pthread_attr_t attr;
    pthread_t thread;
    job j = {f, COOK_TORRANCE_STATUS_PANIC, ""};
    int ok = pthread_attr_init(&attr) == 0 &&
             pthread_attr_setstack(&attr, stack, STACK_BYTES) == 0 &&
             pthread_create(&thread, &attr, run, &j) == 0 && pthread_join(thread, NULL) == 0;
    size_t untouched = 0;
    while (untouched < STACK_BYTES && stack[untouched] == PATTERN) ++untouched;
    pthread_attr_destroy(&attr);
    free(stack);
    if (!ok || j.status != COOK_TORRANCE_STATUS_OK) {
        fprintf(stderr, "%s: status %u (%s)\n", name, (unsigned)j.status, j.message);
        return 0;
    }
    return STACK_BYTES - untouched;
}

int main(void) {
    static const char *const presets[MATERIALS] = {"gold",    "silver", "copper", "aluminium",
                                                   "glass",   "plastic", "iron",  "diamond"};
    for (int k = 0; k < MATERIALS; ++k) {
        if (cook_torrance_material_preset(presets[k], &materials[k]) != COOK_TORRANCE_STATUS_OK)
            return 1;
        /* Gold, silver and copper compensated. */
        if (k < 3)
            materials[k].multiscatter =
                k == 1 ? COOK_TORRANCE_MULTISCATTER_LOBE : COOK_TORRANCE_MULTISCATTER_SCALE;
    }
    uint32_t state = 12345;
    for (int i = 0; i < COUNT; ++i) {
        state = state * 1664525u + 1013904223u;
        const float a = (float)(state >> 8) / 16777216.0f;
        const cook_torrance_vec3 z = {0.0f, 0.0f, 1.0f}, x = {1.0f, 0.0f, 0.0f};
        const cook_torrance_vec3 toward = {0.3f * a, 0.1f, 0.9f}, away = {-0.2f, 0.4f * a, 0.8f};
        const cook_torrance_vec3 grey = {0.2f, 0.3f, 0.4f}, white = {1.0f, 1.0f, 1.0f};
        n[i] = z;
        t[i] = x;
        l[i] = toward;
        v[i] = away;
        diffuse[i] = grey;
        specular[i] = white;
        ids[i] = (state >> 4) % MATERIALS;
        roughness[i] = 0.05f + 0.5f * a;
        roughness_y[i] = 0.1f + 0.3f * a;
        u[3 * i] = a;
        u[3 * i + 1] = 1.0f - a;
        u[3 * i + 2] = 0.5f;
    }
    const struct {
        call f;
        const char *name;
    } calls[] = {{eval, "cook_torrance_eval"},
                 {eval_batch, "cook_torrance_eval_batch"},
                 {eval_batch_indexed, "cook_torrance_eval_batch_indexed"},
                 {sample_batch, "cook_torrance_sample_batch"},
                 {eval_hits, "cook_torrance_eval_hits"},
                 {pdf_hits, "cook_torrance_pdf_hits"},
                 {sample_hits, "cook_torrance_sample_hits"}};
    const size_t thread = depth(nothing, "nothing");
    if (thread == 0) return 1;
    printf("thread %zu\n", thread);
    for (size_t k = 0; k < sizeof calls / sizeof calls[0]; ++k) {
        const size_t used = depth(calls[k].f, calls[k].name);
        if (used == 0) return 1;
        printf("stack %s %zu\n", calls[k].name, used > thread ? used - thread : 0);
    }
    return 0;
}
