/* bench_peer.h — the fast-math peer of `make bench` (see bench_peer.c). */
#ifndef BENCH_PEER_H
#define BENCH_PEER_H

#include <stddef.h>

/* The default material's parameters, as the peer uses them (a grey index). */
typedef struct {
    float roughness, eta;
    float diffuse[3], specular[3];
} bench_peer_material;

/* r/g/b[i] = the default material's value at normal n[i], light l[i], view v[i]. */
void bench_peer_eval_soa(const bench_peer_material *m, const float *nx, const float *ny, const float *nz,
                         const float *lx, const float *ly, const float *lz, const float *vx, const float *vy,
                         const float *vz, float *r, float *g, float *b, size_t count);

#endif
