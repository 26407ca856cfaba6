/* obj.c — see obj.h. */
#include "obj.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vec.h"

typedef struct { float *data; size_t count, capacity; } floats;
typedef struct { long *data; size_t count, capacity; } longs;

/* Makes room for one more element of `size` bytes in *data, which holds `count` of
 * `*capacity`. */
static int reserve(void **data, size_t *capacity, size_t count, size_t size) {
    if (count < *capacity) return 1;
    size_t cap = *capacity ? 2 * *capacity : 1024;
    void *p = realloc(*data, cap * size);
    if (!p) return 0;
    *data = p;
    *capacity = cap;
    return 1;
}

static int floats_push(floats *a, float x) {
    void *data = a->data;
    if (!reserve(&data, &a->capacity, a->count, sizeof x)) return 0;
    a->data = data;
    a->data[a->count++] = x;
    return 1;
}

static int longs_push(longs *a, long x) {
    void *data = a->data;
    if (!reserve(&data, &a->capacity, a->count, sizeof x)) return 0;
    a->data = data;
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

int load_obj(const char *path, mesh *out, char *error, size_t error_len) {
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

void frame_mesh(mesh *m) {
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

void mesh_free(mesh *m) {
    free(m->positions);
    free(m->normals);
    m->positions = m->normals = NULL;
}
