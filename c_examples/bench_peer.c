/* bench_peer.c — the competent user's alternative to the library, for `make bench` to race.
 *
 * The default material (Beckmann D, V-cavity G, dielectric Fresnel, Lambert; physical form)
 * written as a branch-free loop over structures of arrays, as someone who knows SIMD writes it
 * without this library. The Makefile compiles this file alone with
 * `gcc -O3 -march=native -ffast-math`, so that the loop is vectorized with glibc's vector
 * `expf` and reciprocal estimates; bench.c links it and measures it in the same run as the
 * library. Its answers are not checked against anything: fast-math gives up exactly what the
 * library promises (accuracy at grazing angles and sharp highlights, no NaN).
 */
#include <math.h>
#include <stddef.h>

#include "bench_peer.h"

void bench_peer_eval_soa(const bench_peer_material *m, const float *restrict nx, const float *restrict ny,
                         const float *restrict nz, const float *restrict lx, const float *restrict ly,
                         const float *restrict lz, const float *restrict vx, const float *restrict vy,
                         const float *restrict vz, float *restrict r, float *restrict g, float *restrict b,
                         size_t count) {
    const float pi = 3.14159265358979f, m2 = m->roughness * m->roughness, eta2 = m->eta * m->eta;
    for (size_t i = 0; i < count; ++i) {
        float rn = 1.0f / sqrtf(nx[i] * nx[i] + ny[i] * ny[i] + nz[i] * nz[i]);
        float rl = 1.0f / sqrtf(lx[i] * lx[i] + ly[i] * ly[i] + lz[i] * lz[i]);
        float rv = 1.0f / sqrtf(vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
        float ux = lx[i] * rl + vx[i] * rv, uy = ly[i] * rl + vy[i] * rv, uz = lz[i] * rl + vz[i] * rv;
        float rh = 1.0f / sqrtf(ux * ux + uy * uy + uz * uz);
        float nl = (nx[i] * lx[i] + ny[i] * ly[i] + nz[i] * lz[i]) * rn * rl;
        float nv = (nx[i] * vx[i] + ny[i] * vy[i] + nz[i] * vz[i]) * rn * rv;
        float nh = (nx[i] * ux + ny[i] * uy + nz[i] * uz) * rn * rh;
        float vh = (vx[i] * ux + vy[i] * uy + vz[i] * uz) * rv * rh;
        float nh2 = nh * nh;
        float d = expf((nh2 - 1.0f) / (m2 * nh2)) / (pi * m2 * nh2 * nh2);
        float k = 2.0f * nh / vh;
        float shadow = fminf(1.0f, fminf(k * nv, k * nl));
        float gg = sqrtf(eta2 + vh * vh - 1.0f);
        float s = (gg - vh) / (gg + vh), t = (vh * (gg + vh) - 1.0f) / (vh * (gg - vh) + 1.0f);
        float f = 0.5f * s * s * (1.0f + t * t);
        float spec = f * d * shadow / (4.0f * nv);
        int lit = nl > 0.0f && nv > 0.0f;
        float diffuse = nl / pi;
        r[i] = lit ? m->diffuse[0] * diffuse + m->specular[0] * spec : 0.0f;
        g[i] = lit ? m->diffuse[1] * diffuse + m->specular[1] * spec : 0.0f;
        b[i] = lit ? m->diffuse[2] * diffuse + m->specular[2] * spec : 0.0f;
    }
}
