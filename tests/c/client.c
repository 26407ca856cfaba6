/* A C caller of every function of cook_torrance.h. It prints one "key value..." line per
 * result; tests/c_client.rs links it against the static and the shared library, runs it, and
 * checks every line against the Rust side. Exits non-zero on the first unexpected status. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cook_torrance.h"

#define CHECK(call, want)                                                                   \
    do {                                                                                    \
        cook_torrance_status s_ = (call);                                                   \
        if (s_ != (want)) {                                                                 \
            char msg_[256];                                                                 \
            cook_torrance_last_error(msg_, sizeof msg_);                                    \
            fprintf(stderr, "%s:%d: %s gave %u (%s), want %u\n", __FILE__, __LINE__, #call, \
                    (unsigned)s_, msg_, (unsigned)(want));                                  \
            return 1;                                                                       \
        }                                                                                   \
    } while (0)

static void print_rgb(const char *key, cook_torrance_rgb c) {
    printf("%s %.9g %.9g %.9g\n", key, c.r, c.g, c.b);
}

int main(void) {
    enum { COUNT = 4 };
    cook_torrance_material gold, plastic, mats[2];
    cook_torrance_vec3 n = {0.0f, 0.0f, 1.0f}, l = {0.4f, 0.1f, 1.0f}, v = {-0.3f, 0.0f, 1.0f};
    cook_torrance_vec3 ns[COUNT], ls[COUNT], vs[COUNT];
    float nx[COUNT], ny[COUNT], nz[COUNT], lx[COUNT], ly[COUNT], lz[COUNT], vx[COUNT], vy[COUNT],
        vz[COUNT], r[COUNT], g[COUNT], b[COUNT];
    uint32_t ids[COUNT] = {1, 0, 1, 0};
    cook_torrance_rgb one, out[COUNT];
    cook_torrance_terms terms;
    char message[256];
    size_t len;
    int i;

    printf("abi %u %u\n", cook_torrance_abi_version(), (unsigned)COOK_TORRANCE_ABI_VERSION);
    printf("version %s %s\n", cook_torrance_version_string(), COOK_TORRANCE_VERSION_STRING);
    printf("isa %s\n", cook_torrance_isa_name());
    printf("status_str %s|%s\n", cook_torrance_status_str(COOK_TORRANCE_STATUS_INVALID_MATERIAL),
           cook_torrance_status_str(99));

    CHECK(cook_torrance_material_default(&plastic), COOK_TORRANCE_STATUS_OK);
    CHECK(cook_torrance_material_preset("Gold", &gold), COOK_TORRANCE_STATUS_OK);
    CHECK(cook_torrance_material_validate(&gold), COOK_TORRANCE_STATUS_OK);
    printf("gold_eta %.9g %.9g %.9g\n", gold.eta.r, gold.eta.g, gold.eta.b);

    CHECK(cook_torrance_eval(&gold, n, l, v, &one), COOK_TORRANCE_STATUS_OK);
    print_rgb("eval_gold", one);
    CHECK(cook_torrance_eval_terms(&plastic, n, l, v, &terms), COOK_TORRANCE_STATUS_OK);
    printf("terms %.9g %.9g %.9g %.9g %.9g %.9g\n", terms.n_dot_l, terms.n_dot_v, terms.n_dot_h,
           terms.v_dot_h, terms.d, terms.g);
    print_rgb("terms_f", terms.f);
    print_rgb("terms_specular", terms.specular);
    print_rgb("terms_diffuse", terms.diffuse);

    for (i = 0; i < COUNT; ++i) {
        cook_torrance_vec3 li = {0.1f * (float)i, 0.2f, 1.0f};
        ns[i] = n;
        ls[i] = li;
        vs[i] = v;
        nx[i] = n.x; ny[i] = n.y; nz[i] = n.z;
        lx[i] = li.x; ly[i] = li.y; lz[i] = li.z;
        vx[i] = v.x; vy[i] = v.y; vz[i] = v.z;
    }
    CHECK(cook_torrance_eval_batch(&gold, ns, ls, vs, out, COUNT), COOK_TORRANCE_STATUS_OK);
    for (i = 0; i < COUNT; ++i) print_rgb("batch", out[i]);
    {
        cook_torrance_vec3_soa sn = {nx, ny, nz}, sl = {lx, ly, lz}, sv = {vx, vy, vz};
        cook_torrance_rgb_soa so = {r, g, b};
        CHECK(cook_torrance_eval_batch_soa(&gold, sn, sl, sv, so, COUNT), COOK_TORRANCE_STATUS_OK);
        for (i = 0; i < COUNT; ++i) printf("soa %.9g %.9g %.9g\n", r[i], g[i], b[i]);
    }
    mats[0] = plastic;
    mats[1] = gold;
    CHECK(cook_torrance_eval_batch_indexed(mats, 2, ids, ns, ls, vs, out, COUNT),
          COOK_TORRANCE_STATUS_OK);
    for (i = 0; i < COUNT; ++i) print_rgb("indexed", out[i]);

    /* Deliberately bad calls. */
    gold.roughness = -1.0f;
    CHECK(cook_torrance_eval(&gold, n, l, v, &one), COOK_TORRANCE_STATUS_INVALID_MATERIAL);
    len = cook_torrance_last_error(message, sizeof message);
    printf("error %u %s\n", (unsigned)len, message);
    CHECK(cook_torrance_eval(NULL, n, l, v, &one), COOK_TORRANCE_STATUS_NULL_POINTER);
    cook_torrance_last_error(message, sizeof message);
    printf("error_null %s\n", message);
    CHECK(cook_torrance_material_preset("unobtainium", &gold), COOK_TORRANCE_STATUS_INVALID_ARGUMENT);
    CHECK(cook_torrance_eval_batch(NULL, NULL, NULL, NULL, NULL, 0), COOK_TORRANCE_STATUS_OK);

    CHECK(cook_torrance_material_preset("gold", &gold), COOK_TORRANCE_STATUS_OK);
    {
        cook_torrance_sample_result sr, srs[2];
        float pdf, us[6] = {0.5f, 0.25f, 0.75f, 0.9f, 0.1f, 0.2f};
        CHECK(cook_torrance_sample(&gold, n, v, 0.5f, 0.25f, 0.75f, &sr), COOK_TORRANCE_STATUS_OK);
        CHECK(cook_torrance_pdf(&gold, n, sr.l, v, &pdf), COOK_TORRANCE_STATUS_OK);
        printf("sample %.9g %.9g %.9g %.9g %.9g %u\n", sr.l.x, sr.l.y, sr.l.z, sr.pdf, pdf, sr.lobe);
        CHECK(cook_torrance_sample_batch(&gold, ns, vs, us, srs, 2), COOK_TORRANCE_STATUS_OK);
        printf("sample_batch %.9g %.9g\n", srs[0].pdf, srs[1].pdf);
        CHECK(cook_torrance_sample(&gold, n, v, 1.5f, 0.25f, 0.75f, &sr), COOK_TORRANCE_STATUS_INVALID_ARGUMENT);
    }
    {
        /* ABI 2: a tangent, and shading points streamed from hit records. */
        typedef struct { cook_torrance_vec3 n, t, l, v; float roughness, roughness_y; uint32_t id; } record;
        record rec[2] = {{{0.0f, 0.0f, 1.0f}, {1.0f, 0.2f, 0.3f}, {0.4f, 0.1f, 1.0f}, {-0.3f, 0.0f, 1.0f}, 0.2f, 0.6f, 1},
                         {{0.0f, 0.0f, 1.0f}, {1.0f, 0.2f, 0.3f}, {0.1f, 0.3f, 1.0f}, {-0.3f, 0.1f, 1.0f}, 0.5f, 0.1f, 0}};
        float us[6] = {0.5f, 0.25f, 0.75f, 0.9f, 0.1f, 0.2f}, pdf, pdfs[2];
        cook_torrance_material brushed = gold;
        cook_torrance_sample_result sr, srs[2];
        cook_torrance_hits h;
        brushed.roughness_y = 0.05f;
        CHECK(cook_torrance_eval(&brushed, n, l, v, &one), COOK_TORRANCE_STATUS_INVALID_ARGUMENT);
        CHECK(cook_torrance_eval_tangent(&brushed, n, rec[0].t, l, v, &one), COOK_TORRANCE_STATUS_OK);
        print_rgb("eval_tangent", one);
        CHECK(cook_torrance_pdf_tangent(&brushed, n, rec[0].t, l, v, &pdf), COOK_TORRANCE_STATUS_OK);
        CHECK(cook_torrance_sample_tangent(&brushed, n, rec[0].t, v, 0.9f, 0.3f, 0.6f, &sr), COOK_TORRANCE_STATUS_OK);
        printf("tangent %.9g %.9g %.9g %.9g\n", pdf, sr.l.x, sr.l.y, sr.pdf);
        mats[0] = plastic;
        mats[1] = brushed;
        memset(&h, 0, sizeof h);
        h.n.data = &rec[0].n; h.n.stride = sizeof(record);
        h.t.data = &rec[0].t; h.t.stride = sizeof(record);
        h.l.data = &rec[0].l; h.l.stride = sizeof(record);
        h.v.data = &rec[0].v; h.v.stride = sizeof(record);
        h.roughness.data = &rec[0].roughness; h.roughness.stride = sizeof(record);
        h.roughness_y.data = &rec[0].roughness_y; h.roughness_y.stride = sizeof(record);
        h.material_id.data = &rec[0].id; h.material_id.stride = sizeof(record);
        h.u.data = us; h.u.stride = 3 * sizeof(float);
        CHECK(cook_torrance_eval_hits(mats, 2, &h, out, 2), COOK_TORRANCE_STATUS_OK);
        for (i = 0; i < 2; ++i) print_rgb("hits", out[i]);
        CHECK(cook_torrance_pdf_hits(mats, 2, &h, pdfs, 2), COOK_TORRANCE_STATUS_OK);
        CHECK(cook_torrance_sample_hits(mats, 2, &h, srs, 2), COOK_TORRANCE_STATUS_OK);
        printf("pdf_hits %.9g %.9g\n", pdfs[0], pdfs[1]);
        printf("sample_hits %.9g %.9g\n", srs[0].pdf, srs[1].pdf);
        h.t.data = NULL;
        CHECK(cook_torrance_eval_hits(mats, 2, &h, out, 2), COOK_TORRANCE_STATUS_INVALID_ARGUMENT);
        cook_torrance_last_error(message, sizeof message);
        printf("error_hits %s\n", message);
    }
    CHECK(cook_torrance_fresnel(&gold, 1.0f, &one), COOK_TORRANCE_STATUS_OK);
    print_rgb("fresnel_gold_normal", one);
    CHECK(cook_torrance_fresnel(&gold, 1.5f, &one), COOK_TORRANCE_STATUS_INVALID_ARGUMENT);
    {
        float pixels[2 * 1 * 3] = {0.18f, 0.5f, 1.0f, 0.0f, 0.25f, 2.0f};
        CHECK(cook_torrance_image_write("client.exr", pixels, 2, 1, 0.0f), COOK_TORRANCE_STATUS_OK);
        CHECK(cook_torrance_image_write("client.bmp", pixels, 2, 1, 0.0f),
              COOK_TORRANCE_STATUS_INVALID_ARGUMENT);
        CHECK(cook_torrance_image_write("no/such/dir/client.png", pixels, 2, 1, 0.0f),
              COOK_TORRANCE_STATUS_IO);
    }
    printf("done\n");
    return EXIT_SUCCESS;
}
