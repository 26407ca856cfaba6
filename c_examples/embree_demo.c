/* embree_demo.c — ray casting with Embree, shading with cook_torrance.
 *
 * The default scene is a grid of spheres on a checkered ground: each column is a preset
 * (gold, copper, silver, aluminium, chromium, plastic, glass), each row a roughness m from
 * 0.05 to 0.6 going back; the front row, set apart, repeats m = 0.2 in the TOG 1982 form,
 * whose specular term is four times the physical one. Three point lights and an ambient term light it, the
 * lecture's  I = amb + dif + k_s I_s S.  A mesh from an OBJ file can replace the spheres.
 *
 * What it shows, step by step:
 *   1. an Embree device and scene (spheres as RTC_GEOMETRY_TYPE_SPHERE_POINT, triangles),
 *   2. primary rays with stratified anti-aliasing, shadow rays with rtcOccluded1, and mirror
 *      bounces weighted by the Fresnel term (cook_torrance_fresnel), so metals show colour,
 *   3. shading through cook_torrance_eval_batch_indexed: the hits of a tile are gathered and
 *      shaded in one call per light, not one call per pixel,
 *   4. threads over tiles, with FTZ/DAZ set per thread as Embree recommends,
 *   5. the picture written by cook_torrance_image_write (.png, .exr or .hdr).
 *
 * Build:  make -C c_examples embree_demo     (or see c_examples/CMakeLists.txt)
 * Run:    ./embree_demo --width 1280 --height 720 --spp 16 --out demo.png
 *
 * C99; compiles against Embree 3 (Debian's libembree-dev) and Embree 4.
 */
#define _POSIX_C_SOURCE 200809L

#if defined(COOK_TORRANCE_EMBREE4)
#  include <embree4/rtcore.h>
#elif defined(__has_include)
#  if __has_include(<embree4/rtcore.h>)
#    include <embree4/rtcore.h>
#  else
#    include <embree3/rtcore.h>
#  endif
#else
#  include <embree3/rtcore.h>
#endif

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#if defined(__SSE__) || defined(_M_X64)
#  include <pmmintrin.h>
#  include <xmmintrin.h>
#endif

#include "cook_torrance.h"

/* ------------------------------------------------------------------------------------------ */
/* Small vector helpers.                                                                      */

typedef cook_torrance_vec3 vec3;

static vec3 v3(float x, float y, float z) { vec3 r = {x, y, z}; return r; }
static vec3 add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static vec3 sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static vec3 scale(vec3 a, float s) { return v3(a.x * s, a.y * s, a.z * s); }
static float dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static vec3 cross(vec3 a, vec3 b) {
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static vec3 normalize(vec3 a) { return scale(a, 1.0f / sqrtf(dot(a, a))); }

typedef cook_torrance_rgb rgb;
static rgb rgb3(float r, float g, float b) { rgb c = {r, g, b}; return c; }
static rgb rgb_mul(rgb a, rgb b) { return rgb3(a.r * b.r, a.g * b.g, a.b * b.b); }
static rgb rgb_scale(rgb a, float s) { return rgb3(a.r * s, a.g * s, a.b * s); }
static rgb rgb_add(rgb a, rgb b) { return rgb3(a.r + b.r, a.g + b.g, a.b + b.b); }
static float rgb_max(rgb a) { return fmaxf(a.r, fmaxf(a.g, a.b)); }

/* A small per-sample random generator (PCG32), seeded from the pixel and the sample index so
 * that the picture does not depend on how tiles are spread over threads. */
typedef struct { uint64_t state; } rng;
static uint32_t rng_next(rng *r) {
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ULL + 1442695040888963407ULL;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}
static float rng_float(rng *r) { return (float)(rng_next(r) >> 8) * (1.0f / 16777216.0f); }
static rng rng_seed(uint32_t pixel, uint32_t sample) {
    rng r = {((uint64_t)pixel << 32) ^ (uint64_t)sample * 0x9E3779B97F4A7C15ULL};
    rng_next(&r);
    rng_next(&r);
    return r;
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ------------------------------------------------------------------------------------------ */
/* Options.                                                                                   */

typedef struct {
    int width, height, spp, threads, bounces;
    float exposure;
    const char *out;
    const char *scene; /* "spheres", "furnace" or a path to an .obj file */
    int path;          /* --mode path: a path tracer with importance sampling */
    int describe;      /* print the scene layout in pixels and exit */
} options;

static void usage(FILE *to) {
    fprintf(to,
            "usage: embree_demo [options]\n"
            "  --width N        picture width in pixels (default 1280)\n"
            "  --height N       picture height in pixels (default 720)\n"
            "  --spp N          samples per pixel, stratified (default 16)\n"
            "  --threads N      render threads (default: all cores)\n"
            "  --bounces N      mirror bounces after the first hit (default 2)\n"
            "  --exposure EV    exposure in stops, applied when writing (default 0)\n"
            "  --out FILE       output picture, .png, .exr or .hdr (default demo.png)\n"
            "  --scene S        'spheres' (default), 'furnace' (a sphere under a white sky)\n"
            "                   or PATH.obj\n"
            "  --mode M         'direct' (default: the lecture's direct lighting plus mirror\n"
            "                   bounces) or 'path' (path tracing: BRDF sampling, next-event\n"
            "                   estimation with MIS, Russian roulette)\n"
            "  --describe       print where each sphere and shadow lands in the picture, exit\n"
            "  --help           this text\n");
}

/* Parses a whole decimal integer in [lo, hi]. */
static int parse_int(const char *s, int lo, int hi, int *out) {
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) return 0;
    *out = (int)v;
    return 1;
}

static int parse_options(int argc, char **argv, options *o) {
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    o->width = 1280; o->height = 720; o->spp = 16; o->bounces = 2; o->exposure = 0.0f;
    o->threads = cores > 0 ? (int)cores : 1;
    o->out = "demo.png"; o->scene = "spheres"; o->describe = 0; o->path = 0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *value = i + 1 < argc ? argv[i + 1] : NULL;
        int ok = 1, takes_value = 1;
        if (!strcmp(a, "--help")) { usage(stdout); exit(EXIT_SUCCESS); }
        else if (!strcmp(a, "--describe")) { o->describe = 1; takes_value = 0; }
        else if (!value) ok = 0;
        else if (!strcmp(a, "--width")) ok = parse_int(value, 1, 16384, &o->width);
        else if (!strcmp(a, "--height")) ok = parse_int(value, 1, 16384, &o->height);
        else if (!strcmp(a, "--spp")) ok = parse_int(value, 1, 65536, &o->spp);
        else if (!strcmp(a, "--threads")) ok = parse_int(value, 1, 1024, &o->threads);
        else if (!strcmp(a, "--bounces")) ok = parse_int(value, 0, 16, &o->bounces);
        else if (!strcmp(a, "--out")) o->out = value;
        else if (!strcmp(a, "--scene")) o->scene = value;
        else if (!strcmp(a, "--mode")) {
            ok = !strcmp(value, "direct") || !strcmp(value, "path");
            o->path = !strcmp(value, "path");
        }
        else if (!strcmp(a, "--exposure")) {
            char *end;
            o->exposure = strtof(value, &end);
            ok = end != value && !*end && isfinite(o->exposure);
        } else ok = 0;
        if (!ok) {
            fprintf(stderr, "embree_demo: bad option %s%s%s\n", a, value && takes_value ? " " : "",
                    value && takes_value ? value : "");
            usage(stderr);
            return 0;
        }
        i += takes_value;
    }
    return 1;
}

/* ------------------------------------------------------------------------------------------ */
/* A small OBJ reader: v, vn, f in all four index forms (v, v/vt, v/vt/vn, v//vn), negative
 * indices, polygons fanned into triangles; vt, o, g, s, usemtl and mtllib are ignored. Every
 * triangle corner gets its own vertex, with the file's normal or, without one, a smooth
 * normal computed from the faces around the vertex.                                         */

typedef struct {
    float *positions; /* 3 floats per corner */
    float *normals;   /* 3 floats per corner */
    unsigned triangles;
} mesh;

typedef struct { float *data; size_t count, capacity; } floats;
typedef struct { long *data; size_t count, capacity; } longs;

static int floats_push(floats *a, float x) {
    if (a->count == a->capacity) {
        size_t cap = a->capacity ? 2 * a->capacity : 1024;
        float *p = realloc(a->data, cap * sizeof *p);
        if (!p) return 0;
        a->data = p; a->capacity = cap;
    }
    a->data[a->count++] = x;
    return 1;
}
static int longs_push(longs *a, long x) {
    if (a->count == a->capacity) {
        size_t cap = a->capacity ? 2 * a->capacity : 1024;
        long *p = realloc(a->data, cap * sizeof *p);
        if (!p) return 0;
        a->data = p; a->capacity = cap;
    }
    a->data[a->count++] = x;
    return 1;
}

/* Resolves a 1-based or negative OBJ index against `count` items; -1 when out of range. */
static long resolve(long index, size_t count) {
    long n = (long)count;
    if (index > 0 && index <= n) return index - 1;
    if (index < 0 && -index <= n) return n + index;
    return -1;
}

static int load_obj(const char *path, mesh *out, char *error, size_t error_len) {
    FILE *f = fopen(path, "r");
    floats v = {0}, vn = {0};
    longs corners = {0}; /* (position, normal or -1) per triangle corner */
    char line[4096];
    long line_no = 0;
    int ok = 1;
    if (!f) {
        snprintf(error, error_len, "%s: %s", path, strerror(errno));
        return 0;
    }
    while (ok && fgets(line, sizeof line, f)) {
        char *s = line;
        ++line_no;
        while (*s == ' ' || *s == '\t') ++s;
        if (s[0] == 'v' && (s[1] == ' ' || s[1] == '\t' || (s[1] == 'n' && (s[2] == ' ' || s[2] == '\t')))) {
            int normal = s[1] == 'n';
            char *p = s + (normal ? 2 : 1), *end;
            for (int k = 0; k < 3 && ok; ++k) {
                float x = strtof(p, &end);
                if (end == p || !isfinite(x)) {
                    snprintf(error, error_len, "%s:%ld: expected three numbers after '%s'", path,
                             line_no, normal ? "vn" : "v");
                    ok = 0;
                } else {
                    ok = floats_push(normal ? &vn : &v, x);
                    p = end;
                }
            }
        } else if (s[0] == 'f' && (s[1] == ' ' || s[1] == '\t')) {
            long face[3][2];
            int n = 0;
            char *p = s + 1;
            for (;;) {
                char *end;
                while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') ++p;
                if (!*p) break;
                long pi = strtol(p, &end, 10), ni = 0;
                if (end == p) { ok = 0; break; }
                p = end;
                if (*p == '/') {
                    ++p;
                    if (*p != '/') { strtol(p, &end, 10); if (end == p) { ok = 0; break; } p = end; }
                    if (*p == '/') {
                        ++p;
                        ni = strtol(p, &end, 10);
                        if (end == p) { ok = 0; break; }
                        p = end;
                    }
                }
                if (*p && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') { ok = 0; break; }
                long rp = resolve(pi, v.count / 3), rn = ni ? resolve(ni, vn.count / 3) : -1;
                if (rp < 0 || (ni && rn < 0)) {
                    snprintf(error, error_len, "%s:%ld: face index out of range", path, line_no);
                    ok = 0;
                    break;
                }
                /* Fan triangulation: (first, previous, current). */
                if (n < 2) { face[n][0] = rp; face[n][1] = rn; ++n; continue; }
                face[2][0] = rp; face[2][1] = rn;
                for (int k = 0; k < 3 && ok; ++k) ok = longs_push(&corners, face[k][0]) && longs_push(&corners, face[k][1]);
                face[1][0] = rp; face[1][1] = rn;
                ++n;
            }
            if (ok && n < 3) {
                snprintf(error, error_len, "%s:%ld: a face needs at least three vertices", path, line_no);
                ok = 0;
            } else if (!ok && !error[0]) {
                snprintf(error, error_len, "%s:%ld: malformed face", path, line_no);
            }
        }
    }
    fclose(f);
    if (ok && corners.count == 0) {
        snprintf(error, error_len, "%s: no faces", path);
        ok = 0;
    }
    if (ok) {
        size_t count = corners.count / 2;
        float *smooth = calloc(v.count ? v.count : 1, sizeof *smooth);
        out->positions = malloc(count * 3 * sizeof(float));
        out->normals = malloc(count * 3 * sizeof(float));
        out->triangles = (unsigned)(count / 3);
        ok = smooth && out->positions && out->normals;
        if (!ok) snprintf(error, error_len, "%s: out of memory", path);
        /* Smooth normals: each face adds its area-weighted normal to its vertices. */
        for (size_t t = 0; ok && t < count / 3; ++t) {
            const long *c = corners.data + 6 * t;
            vec3 p0 = v3(v.data[3 * c[0]], v.data[3 * c[0] + 1], v.data[3 * c[0] + 2]);
            vec3 p1 = v3(v.data[3 * c[2]], v.data[3 * c[2] + 1], v.data[3 * c[2] + 2]);
            vec3 p2 = v3(v.data[3 * c[4]], v.data[3 * c[4] + 1], v.data[3 * c[4] + 2]);
            vec3 face_n = cross(sub(p1, p0), sub(p2, p0));
            for (int k = 0; k < 3; ++k) {
                float *s = smooth + 3 * c[2 * k];
                s[0] += face_n.x; s[1] += face_n.y; s[2] += face_n.z;
            }
        }
        for (size_t i = 0; ok && i < count; ++i) {
            long pi = corners.data[2 * i], ni = corners.data[2 * i + 1];
            const float *nsrc = ni >= 0 ? vn.data + 3 * ni : smooth + 3 * pi;
            vec3 nn = v3(nsrc[0], nsrc[1], nsrc[2]);
            float len2 = dot(nn, nn);
            nn = len2 > 0.0f ? scale(nn, 1.0f / sqrtf(len2)) : v3(0.0f, 1.0f, 0.0f);
            memcpy(out->positions + 3 * i, v.data + 3 * pi, 3 * sizeof(float));
            out->normals[3 * i] = nn.x; out->normals[3 * i + 1] = nn.y; out->normals[3 * i + 2] = nn.z;
        }
        free(smooth);
        if (!ok) { free(out->positions); free(out->normals); }
    } else if (!error[0]) {
        snprintf(error, error_len, "%s:%ld: out of memory", path, line_no);
    }
    free(v.data); free(vn.data); free(corners.data);
    return ok;
}

/* Scales and moves the mesh so that it stands on the ground (y = 0), centred, 2.4 units tall
 * at most and 3 units wide at most. */
static void frame_mesh(mesh *m) {
    size_t n = (size_t)m->triangles * 3;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            lo[k] = fminf(lo[k], m->positions[3 * i + k]);
            hi[k] = fmaxf(hi[k], m->positions[3 * i + k]);
        }
    float extent = fmaxf(fmaxf((hi[0] - lo[0]) / 3.0f, (hi[1] - lo[1]) / 2.4f), (hi[2] - lo[2]) / 3.0f);
    float s = extent > 0.0f ? 1.0f / extent : 1.0f;
    for (size_t i = 0; i < n; ++i) {
        float *p = m->positions + 3 * i;
        p[0] = (p[0] - 0.5f * (lo[0] + hi[0])) * s;
        p[1] = (p[1] - lo[1]) * s;
        p[2] = (p[2] - 0.5f * (lo[2] + hi[2])) * s + 2.0f;
    }
}

/* ------------------------------------------------------------------------------------------ */
/* The scene: Embree geometry plus, per primitive, an index into a material table.            */

enum { COLUMNS = 7, ROWS = 6, MAX_MATERIALS = COLUMNS * ROWS + 3, LIGHTS = 3 };
static const char *const column_presets[COLUMNS] = {"gold", "copper", "silver", "aluminium",
                                                    "chromium", "plastic", "glass"};
/* Row 0, in front and set apart, is the TOG 1982 row; rows 1 to 5 go back from m = 0.05. */
static const float row_roughness[ROWS] = {0.2f, 0.05f, 0.1f, 0.2f, 0.35f, 0.6f};
#define TOG_ROW 0

typedef struct { vec3 position; rgb intensity; } light;

typedef struct {
    RTCDevice device;
    RTCScene scene;
    unsigned ground_geom, spheres_geom, mesh_geom;
    cook_torrance_material materials[MAX_MATERIALS];
    unsigned material_count;
    unsigned ground_dark, ground_light, mesh_material;
    float *sphere_data;        /* x, y, z, radius per sphere */
    unsigned sphere_count;
    const float *mesh_normals; /* 3 floats per corner, for smooth shading */
    light lights[LIGHTS];
    unsigned light_count;
    rgb ambient;
    int uniform_sky; /* the furnace: radiance 1 from every direction */
    vec3 eye, look_at;
    float fov_y;
} scene;

static void embree_error(void *user, enum RTCError code, const char *message) {
    (void)user;
    fprintf(stderr, "embree_demo: Embree error %d: %s\n", (int)code, message);
}

/* Whether a cook_torrance call succeeded; if not, prints its last-error message. */
static int ok(cook_torrance_status status) {
    if (status != COOK_TORRANCE_STATUS_OK) {
        char msg[512];
        cook_torrance_last_error(msg, sizeof msg);
        fprintf(stderr, "embree_demo: %s\n", msg);
    }
    return status == COOK_TORRANCE_STATUS_OK;
}

static int preset(const char *name, cook_torrance_material *m) {
    return ok(cook_torrance_material_preset(name, m));
}

/* The ground: a large quad of two triangles at y = 0, checkered by material. */
static unsigned add_ground(scene *s) {
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4);
    unsigned *i = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 2);
    const float quad[12] = {-60, 0, -60, 60, 0, -60, 60, 0, 60, -60, 0, 60};
    const unsigned tris[6] = {0, 2, 1, 0, 3, 2};
    memcpy(v, quad, sizeof quad);
    memcpy(i, tris, sizeof tris);
    /* Commit the geometry before attaching it; the scene keeps its own reference. */
    rtcCommitGeometry(g);
    unsigned id = rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    return id;
}

static int build_spheres(scene *s) {
    s->sphere_count = COLUMNS * ROWS;
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    float *p = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), s->sphere_count);
    s->sphere_data = malloc(4 * sizeof(float) * s->sphere_count);
    if (!p || !s->sphere_data) { rtcReleaseGeometry(g); return 0; }
    for (unsigned row = 0; row < ROWS; ++row) {
        for (unsigned col = 0; col < COLUMNS; ++col) {
            unsigned k = row * COLUMNS + col;
            cook_torrance_material *m = &s->materials[k];
            if (!preset(column_presets[col], m)) { rtcReleaseGeometry(g); return 0; }
            m->roughness = row_roughness[row];
            if (row == TOG_ROW) m->form = COOK_TORRANCE_FORM_TOG1982;
            if (!strcmp(column_presets[col], "plastic")) m->diffuse = rgb3(0.55f, 0.08f, 0.06f);
            float *c = s->sphere_data + 4 * k;
            c[0] = ((float)col - 0.5f * (COLUMNS - 1)) * 1.05f;
            c[1] = 0.42f;
            c[2] = (float)row * 1.05f + (row == TOG_ROW ? -0.35f : 0.0f);
            c[3] = 0.42f;
            memcpy(p + 4 * k, c, 4 * sizeof(float));
        }
    }
    s->material_count = COLUMNS * ROWS;
    rtcCommitGeometry(g);
    s->spheres_geom = rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    return 1;
}

static int build_mesh(scene *s, mesh *m) {
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    size_t corners = (size_t)m->triangles * 3;
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), corners);
    unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m->triangles);
    if (!v || !idx) { rtcReleaseGeometry(g); return 0; }
    memcpy(v, m->positions, corners * 3 * sizeof(float));
    for (size_t i = 0; i < corners; ++i) idx[i] = (unsigned)i;
    rtcCommitGeometry(g);
    s->mesh_geom = rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    s->mesh_normals = m->normals;
    s->mesh_material = s->material_count;
    if (!preset("gold", &s->materials[s->material_count++])) return 0;
    return 1;
}

/* The white furnace: one sphere of GGX (alpha 0.5, Smith, F = 1, no diffuse term) under a sky
 * of radiance 1 from every direction, no lights. A pixel then shows the material's
 * directional albedo at its view angle: 0.6878 at the centre, where the view is normal. */
static int build_furnace(scene *s) {
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    float *p = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1);
    s->sphere_data = malloc(4 * sizeof(float));
    if (!p || !s->sphere_data) { rtcReleaseGeometry(g); return 0; }
    const float sphere[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    memcpy(p, sphere, sizeof sphere);
    memcpy(s->sphere_data, sphere, sizeof sphere);
    s->sphere_count = 1;
    rtcCommitGeometry(g);
    s->spheres_geom = rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    cook_torrance_material *m = &s->materials[s->material_count++];
    if (cook_torrance_material_default(m) != COOK_TORRANCE_STATUS_OK) return 0;
    m->distribution = COOK_TORRANCE_DISTRIBUTION_GGX;
    m->masking = COOK_TORRANCE_MASKING_SMITH;
    m->fresnel = COOK_TORRANCE_FRESNEL_ONE;
    m->roughness = 0.5f;
    m->diffuse = rgb3(0.0f, 0.0f, 0.0f);
    s->eye = v3(0.0f, 0.0f, -4.0f);
    s->look_at = v3(0.0f, 0.0f, 0.0f);
    s->fov_y = 35.0f;
    s->light_count = 0;
    s->uniform_sky = 1;
    return 1;
}

static int build_scene(scene *s, const options *o, mesh *m) {
    char config[64];
    snprintf(config, sizeof config, "threads=%d", o->threads);
    s->device = rtcNewDevice(config);
    if (!s->device) {
        fprintf(stderr, "embree_demo: cannot create an Embree device (error %d)\n", (int)rtcGetDeviceError(NULL));
        return 0;
    }
    rtcSetDeviceErrorFunction(s->device, embree_error, NULL);
    s->scene = rtcNewScene(s->device);
    s->spheres_geom = s->mesh_geom = s->ground_geom = RTC_INVALID_GEOMETRY_ID;
    if (!strcmp(o->scene, "furnace")) {
        if (!build_furnace(s)) return 0;
        rtcCommitScene(s->scene);
        return 1;
    }
    s->ground_geom = add_ground(s);
    if (m) {
        if (!build_mesh(s, m)) return 0;
        s->eye = v3(0.0f, 2.2f, -4.2f);
        s->look_at = v3(0.0f, 0.9f, 2.0f);
        s->fov_y = 40.0f;
    } else {
        if (!build_spheres(s)) return 0;
        s->eye = v3(0.0f, 3.9f, -4.4f);
        s->look_at = v3(0.0f, 0.1f, 2.5f);
        s->fov_y = 50.0f;
    }
    /* The checkered ground: two grey plastics. */
    s->ground_dark = s->material_count;
    s->ground_light = s->material_count + 1;
    for (unsigned k = 0; k < 2; ++k) {
        cook_torrance_material *g = &s->materials[s->material_count++];
        if (!preset("plastic", g)) return 0;
        g->roughness = 0.35f;
        g->diffuse = k ? rgb3(0.55f, 0.55f, 0.52f) : rgb3(0.22f, 0.22f, 0.24f);
        g->specular = rgb3(0.6f, 0.6f, 0.6f);
    }
    /* Three point lights (intensity / distance²) and an ambient term. */
    s->lights[0].position = v3(-5.0f, 7.0f, -3.0f); s->lights[0].intensity = rgb3(60.0f, 55.0f, 48.0f);
    s->lights[1].position = v3(6.0f, 4.5f, -1.0f);  s->lights[1].intensity = rgb3(14.0f, 17.0f, 22.0f);
    s->lights[2].position = v3(1.0f, 6.0f, 11.0f);  s->lights[2].intensity = rgb3(40.0f, 40.0f, 40.0f);
    s->light_count = LIGHTS;
    s->ambient = rgb3(0.04f, 0.045f, 0.055f);
    rtcCommitScene(s->scene);
    return 1;
}

static void release_scene(scene *s) {
    if (s->scene) rtcReleaseScene(s->scene);
    if (s->device) rtcReleaseDevice(s->device);
    free(s->sphere_data);
}

/* The sky seen in direction d: a gradient from a pale horizon to a blue zenith, or the
 * furnace's uniform white. */
static rgb sky(const scene *s, vec3 d) {
    if (s->uniform_sky) return rgb3(1.0f, 1.0f, 1.0f);
    float t = fmaxf(0.0f, d.y);
    return rgb_add(rgb_scale(rgb3(0.62f, 0.65f, 0.70f), 1.0f - t), rgb_scale(rgb3(0.16f, 0.30f, 0.62f), t));
}

/* ------------------------------------------------------------------------------------------ */
/* The camera.                                                                                */

typedef struct { vec3 eye, forward, right, up; float tan_half_y, aspect; } camera;

static camera make_camera(const scene *s, const options *o) {
    camera c;
    c.eye = s->eye;
    c.forward = normalize(sub(s->look_at, s->eye));
    c.right = normalize(cross(v3(0.0f, 1.0f, 0.0f), c.forward));
    c.up = cross(c.forward, c.right);
    c.tan_half_y = tanf(0.5f * s->fov_y * 3.14159265f / 180.0f);
    c.aspect = (float)o->width / (float)o->height;
    return c;
}

/* The direction through picture position (px, py) in pixels, top-left origin. */
static vec3 camera_ray(const camera *c, const options *o, float px, float py) {
    float x = (2.0f * px / (float)o->width - 1.0f) * c->tan_half_y * c->aspect;
    float y = (1.0f - 2.0f * py / (float)o->height) * c->tan_half_y;
    return normalize(add(c->forward, add(scale(c->right, x), scale(c->up, y))));
}

/* Where world point p lands in the picture (pixels). */
static void project(const camera *c, const options *o, vec3 p, float *px, float *py) {
    vec3 d = sub(p, c->eye);
    float z = dot(d, c->forward);
    float x = dot(d, c->right) / (z * c->tan_half_y * c->aspect);
    float y = dot(d, c->up) / (z * c->tan_half_y);
    *px = 0.5f * (x + 1.0f) * (float)o->width;
    *py = 0.5f * (1.0f - y) * (float)o->height;
}

/* ------------------------------------------------------------------------------------------ */
/* Embree 3 / 4 query wrappers.                                                               */

static void intersect1(RTCScene s, struct RTCRayHit *rh) {
#if RTC_VERSION_MAJOR >= 4
    rtcIntersect1(s, rh, NULL);
#else
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(s, &ctx, rh);
#endif
}

/* Whether the segment from `origin` along `dir` up to `far` is blocked. */
static int occluded1(RTCScene s, vec3 origin, vec3 dir, float far) {
    struct RTCRay r;
    r.org_x = origin.x; r.org_y = origin.y; r.org_z = origin.z;
    r.dir_x = dir.x; r.dir_y = dir.y; r.dir_z = dir.z;
    r.tnear = 1e-3f; r.tfar = far; r.time = 0.0f; r.mask = 0xFFFFFFFFu; r.id = 0; r.flags = 0;
#if RTC_VERSION_MAJOR >= 4
    rtcOccluded1(s, &r, NULL);
#else
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(s, &ctx, &r);
#endif
    return r.tfar < 0.0f; /* Embree sets tfar to -inf on a hit */
}

/* ------------------------------------------------------------------------------------------ */
/* Rendering: threads take tiles; within a tile, every pass traces one sample per pixel, and
 * the hits of a pass are shaded together, one cook_torrance call per light.                 */

enum { TILE = 16, TILE_PIXELS = TILE * TILE };

typedef struct {
    const scene *s;
    const options *o;
    camera cam;
    float *image; /* width * height * 3 */
    pthread_mutex_t lock;
    int next_tile, tiles, tiles_done;
    double start, last_report;
    /* Totals, added under the lock as each thread finishes. */
    unsigned long long primary_rays, shadow_rays, bounce_rays, evaluations;
    double embree_seconds, shading_seconds;
    int failed;
} render_job;

/* What one thread keeps for a pass over its tile. */
typedef struct {
    vec3 origin[TILE_PIXELS], dir[TILE_PIXELS];
    rgb throughput[TILE_PIXELS], radiance[TILE_PIXELS];
    int alive[TILE_PIXELS];
    vec3 hit_p[TILE_PIXELS], hit_n[TILE_PIXELS], hit_v[TILE_PIXELS];
    uint32_t hit_material[TILE_PIXELS];
    /* The batch handed to cook_torrance for one light: the lit hits only. */
    vec3 batch_n[TILE_PIXELS], batch_l[TILE_PIXELS], batch_v[TILE_PIXELS];
    uint32_t batch_ids[TILE_PIXELS], batch_slot[TILE_PIXELS];
    rgb batch_out[TILE_PIXELS], batch_scale[TILE_PIXELS];
    /* Path tracing: the MIS weight a ray that escapes to the sky gets, the density with which
     * the sky sampler would have chosen its direction, and the sampling batch. */
    float miss_weight[TILE_PIXELS], sky_pdf[TILE_PIXELS], batch_u[3 * TILE_PIXELS];
    cook_torrance_sample_result batch_samples[TILE_PIXELS];
    unsigned long long primary_rays, shadow_rays, bounce_rays, evaluations;
    double embree_seconds, shading_seconds;
} tile_state;

static void report(render_job *job) {
    double t = now();
    if (t - job->start > 1.0 && t - job->last_report > 0.5) {
        fprintf(stderr, "\rembree_demo: rendering %3d%%", 100 * job->tiles_done / job->tiles);
        job->last_report = t;
    }
}

/* The material of a hit: per sphere, per mesh, or the ground's checker. */
static uint32_t material_of(const scene *s, unsigned geom, unsigned prim, vec3 p) {
    if (geom == s->spheres_geom) return prim;
    if (geom == s->mesh_geom) return s->mesh_material;
    return ((int)floorf(p.x) + (int)floorf(p.z)) & 1 ? s->ground_light : s->ground_dark;
}

/* Traces the live rays of a pass and records their hits; misses take the sky. */
static void trace(render_job *job, tile_state *t, int count) {
    const scene *s = job->s;
    double t0 = now();
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        struct RTCRayHit rh;
        rh.ray.org_x = t->origin[i].x; rh.ray.org_y = t->origin[i].y; rh.ray.org_z = t->origin[i].z;
        rh.ray.dir_x = t->dir[i].x; rh.ray.dir_y = t->dir[i].y; rh.ray.dir_z = t->dir[i].z;
        rh.ray.tnear = 1e-3f; rh.ray.tfar = INFINITY; rh.ray.time = 0.0f;
        rh.ray.mask = 0xFFFFFFFFu; rh.ray.id = 0; rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        intersect1(s->scene, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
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
        t->hit_n[i] = n;
        t->hit_v[i] = v;
        t->hit_material[i] = material_of(s, rh.hit.geomID, rh.hit.primID, p);
    }
    t->embree_seconds += now() - t0;
}

/* Shades the live hits of a pass: ambient (in direct mode; a path tracer gets it from the
 * sky), then each light in one batched call. */
static int shade(render_job *job, tile_state *t, int count) {
    const scene *s = job->s;
    for (int i = 0; i < count && !job->o->path; ++i) {
        if (!t->alive[i]) continue;
        const cook_torrance_material *m = &s->materials[t->hit_material[i]];
        rgb amb = rgb_mul(s->ambient, m->diffuse); /* the lecture's I_a R_a */
        t->radiance[i] = rgb_add(t->radiance[i], rgb_mul(t->throughput[i], amb));
    }
    for (unsigned k = 0; k < s->light_count; ++k) {
        const light *lt = &s->lights[k];
        size_t batch = 0;
        double t0 = now();
        for (int i = 0; i < count; ++i) {
            if (!t->alive[i]) continue;
            vec3 to_light = sub(lt->position, t->hit_p[i]);
            float dist2 = dot(to_light, to_light), dist = sqrtf(dist2);
            vec3 l = scale(to_light, 1.0f / dist);
            if (dot(l, t->hit_n[i]) <= 0.0f) continue;
            ++t->shadow_rays;
            if (occluded1(s->scene, add(t->hit_p[i], scale(t->hit_n[i], 1e-3f)), l, dist)) continue;
            t->batch_n[batch] = t->hit_n[i];
            t->batch_l[batch] = l;
            t->batch_v[batch] = t->hit_v[i];
            t->batch_ids[batch] = t->hit_material[i];
            t->batch_slot[batch] = (uint32_t)i;
            t->batch_scale[batch] = rgb_scale(lt->intensity, 1.0f / dist2);
            ++batch;
        }
        double t1 = now();
        t->embree_seconds += t1 - t0;
        cook_torrance_status st = cook_torrance_eval_batch_indexed(
            s->materials, s->material_count, t->batch_ids, t->batch_n, t->batch_l, t->batch_v, t->batch_out, batch);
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

/* Continues each live path on a purely specular material (no diffuse term: the metals and
 * the glass) as a mirror reflection weighted by k_s·F(n·v), the direction spread by the
 * roughness so that rough metals reflect blurrily as samples accumulate. Diffuse materials
 * end the path: their look is the lecture's direct lighting. */
static int bounce(render_job *job, tile_state *t, int count, rng *rngs) {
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

/* The power heuristic of multiple importance sampling (Veach 1997), for one sample of each. */
static float power_heuristic(float pdf, float other) {
    float a = pdf * pdf, b = other * other;
    return a + b > 0.0f ? a / (a + b) : 0.0f;
}

/* A direction about n, cosine-weighted, and its density cos/pi. */
static vec3 cosine_about(vec3 n, rng *r, float *pdf) {
    vec3 t = fabsf(n.x) > 0.5f ? v3(0.0f, 1.0f, 0.0f) : v3(1.0f, 0.0f, 0.0f);
    vec3 a = normalize(cross(n, t)), b = cross(n, a);
    float u1 = rng_float(r), u2 = rng_float(r), radius = sqrtf(u1), phi = 6.2831853f * u2;
    float z = sqrtf(fmaxf(0.0f, 1.0f - u1));
    *pdf = z / 3.14159265f;
    return add(add(scale(a, radius * cosf(phi)), scale(b, radius * sinf(phi))), scale(n, z));
}

/* Path tracing, next-event estimation of the sky: a cosine-weighted direction per hit, a shadow
 * ray, and the unoccluded ones shaded in one batch, weighted by MIS against BRDF sampling. */
static int sample_sky(render_job *job, tile_state *t, int count, rng *rngs) {
    const scene *s = job->s;
    size_t batch = 0;
    double t0 = now();
    for (int i = 0; i < count; ++i) {
        if (!t->alive[i]) continue;
        float pdf;
        vec3 d = cosine_about(t->hit_n[i], &rngs[i], &pdf);
        ++t->shadow_rays;
        if (pdf <= 0.0f || occluded1(s->scene, add(t->hit_p[i], scale(t->hit_n[i], 1e-3f)), d, INFINITY)) continue;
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
static int sample_brdf(render_job *job, tile_state *t, int count, rng *rngs, int depth) {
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
            t->miss_weight[i] = power_heuristic(r->pdf, fmaxf(0.0f, dot(n, r->l)) / 3.14159265f);
            ++t->bounce_rays;
        }
    }
    t->shading_seconds += now() - t0;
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
            if (!shade(job, t, count)) return 0;
            if (o->path && !sample_sky(job, t, count, rngs)) return 0;
            if (depth < o->bounces &&
                !(o->path ? sample_brdf(job, t, count, rngs, depth) : bounce(job, t, count, rngs)))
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

/* Whether ground point p is what the camera sees through its pixel, inside the picture. */
static int ground_visible(const scene *s, const camera *c, const options *o, vec3 p, float *px, float *py) {
    vec3 d = sub(p, c->eye);
    float dist = sqrtf(dot(d, d));
    struct RTCRayHit rh;
    project(c, o, p, px, py);
    if (*px < 1.0f || *py < 1.0f || *px > (float)o->width - 2.0f || *py > (float)o->height - 2.0f) return 0;
    d = scale(d, 1.0f / dist);
    rh.ray.org_x = c->eye.x; rh.ray.org_y = c->eye.y; rh.ray.org_z = c->eye.z;
    rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
    rh.ray.tnear = 0.0f; rh.ray.tfar = INFINITY; rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu; rh.ray.id = 0; rh.ray.flags = 0;
    rh.hit.geomID = rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    intersect1(s->scene, &rh);
    return rh.hit.geomID == s->ground_geom && fabsf(rh.ray.tfar - dist) < 1e-3f * dist;
}

/* Whether ground point p sees light k. */
static int sees_light(const scene *s, vec3 p, int k) {
    vec3 d = sub(s->lights[k].position, p);
    float dist = sqrtf(dot(d, d));
    return !occluded1(s->scene, add(p, v3(0.0f, 1e-3f, 0.0f)), scale(d, 1.0f / dist), dist);
}

/* The irradiance at ground point p from every light, or (`visible_only`) from those it sees. */
static float irradiance(const scene *s, vec3 p, int visible_only) {
    float e = 0.0f;
    for (int k = 0; k < LIGHTS; ++k) {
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
    for (int k = 0; k < LIGHTS; ++k) seen += sees_light(s, p, k);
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
        if (k >= 0 ? sees_light(s, q, k) : lights_seen(s, q) < LIGHTS) return 0;
    }
    return 1;
}

/* Prints where each sphere lands in the picture and, where the camera sees them, a ground
 * point in the sphere's shadow from the key light and a ground point of the same checker
 * colour that every light reaches: what tests/c_examples.rs checks the picture by. */
static void describe(const scene *s, const options *o, const camera *c) {
    static const float offsets[8][2] = {{2, 0}, {-2, 0}, {0, 2}, {0, -2}, {2, 2}, {-2, -2}, {2, -2}, {-2, 2}};
    for (unsigned k = 0; k < s->sphere_count; ++k) {
        const float *sp = s->sphere_data + 4 * k;
        const cook_torrance_material *m = &s->materials[k];
        vec3 center = v3(sp[0], sp[1], sp[2]);
        float px, py, ex, ey;
        project(c, o, center, &px, &py);
        project(c, o, add(center, scale(c->up, sp[3])), &ex, &ey);
        printf("sphere %s m=%.2f form=%s x=%.1f y=%.1f r=%.1f", column_presets[k % COLUMNS],
               m->roughness, k / COLUMNS == TOG_ROW ? "tog1982" : "physical", px, py,
               sqrtf((ex - px) * (ex - px) + (ey - py) * (ey - py)));
        /* For each light, walk from the point of contact away from it over the part of the
         * sphere's shadow that the camera sees, take the middle of that run, and keep it if the
         * lights it misses bring at least 40% of its irradiance; its lit twin must get every
         * light and the same irradiance to within 25%. */
        for (int k = 0; k < LIGHTS; ++k) {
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
}

int main(int argc, char **argv) {
    options o;
    scene s;
    mesh m = {0};
    int have_mesh = 0, status = EXIT_FAILURE;
    memset(&s, 0, sizeof s);
    if (!parse_options(argc, argv, &o)) return 2;
    if (cook_torrance_abi_version() != COOK_TORRANCE_ABI_VERSION) {
        fprintf(stderr, "embree_demo: cook_torrance ABI %u, header %u\n", cook_torrance_abi_version(),
                (unsigned)COOK_TORRANCE_ABI_VERSION);
        return EXIT_FAILURE;
    }
    if (strcmp(o.scene, "spheres") && strcmp(o.scene, "furnace")) {
        char error[512] = "";
        if (!load_obj(o.scene, &m, error, sizeof error)) {
            fprintf(stderr, "embree_demo: %s\n", error);
            return EXIT_FAILURE;
        }
        have_mesh = 1;
        frame_mesh(&m);
    }
    if (!build_scene(&s, &o, have_mesh ? &m : NULL)) goto done;

    render_job job;
    memset(&job, 0, sizeof job);
    job.s = &s;
    job.o = &o;
    job.cam = make_camera(&s, &o);
    if (o.describe) {
        describe(&s, &o, &job.cam);
        status = EXIT_SUCCESS;
        goto done;
    }
    job.image = calloc((size_t)o.width * (size_t)o.height * 3, sizeof(float));
    job.tiles = ((o.width + TILE - 1) / TILE) * ((o.height + TILE - 1) / TILE);
    pthread_t *threads = malloc((size_t)o.threads * sizeof *threads);
    if (!job.image || !threads || pthread_mutex_init(&job.lock, NULL)) {
        fprintf(stderr, "embree_demo: out of memory\n");
        free(threads);
        free(job.image);
        goto done;
    }
    job.start = job.last_report = now();
    int started = 0;
    for (; started < o.threads; ++started)
        if (pthread_create(&threads[started], NULL, render_thread, &job)) break;
    if (started == 0) job.failed = 1;
    for (int i = 0; i < started; ++i) pthread_join(threads[i], NULL);
    double wall = now() - job.start;
    pthread_mutex_destroy(&job.lock);
    free(threads);
    if (wall > 1.0) fprintf(stderr, "\rembree_demo: rendering 100%%\n");

    if (!job.failed) {
        if (ok(cook_torrance_image_write(o.out, job.image, (uint32_t)o.width, (uint32_t)o.height, o.exposure))) {
            unsigned long long rays = job.primary_rays + job.shadow_rays + job.bounce_rays;
            double busy = job.embree_seconds + job.shading_seconds;
            printf("resolution %dx%d, %d spp, %d bounces, %d threads, scene %s, mode %s\n", o.width, o.height, o.spp,
                   o.bounces, o.threads, o.scene, o.path ? "path" : "direct");
            printf("rays %llu (primary %llu, shadow %llu, reflection %llu), %.2f Mrays/s\n", rays,
                   job.primary_rays, job.shadow_rays, job.bounce_rays, (double)rays / wall * 1e-6);
            printf("shading evaluations %llu\n", job.evaluations);
            printf("time wall %.3f s; of the threads' time, embree %.1f%%, cook_torrance %.1f%%\n", wall,
                   busy > 0 ? 100.0 * job.embree_seconds / busy : 0.0, busy > 0 ? 100.0 * job.shading_seconds / busy : 0.0);
            printf("wrote %s\n", o.out);
            status = EXIT_SUCCESS;
        }
    }
    free(job.image);
done:
    release_scene(&s);
    if (have_mesh) { free(m.positions); free(m.normals); }
    return status;
}
