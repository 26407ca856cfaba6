/* basic.c — the smallest complete use of cook_torrance.
 *
 * It shows, in order: checking that the loaded library speaks the ABI of the header this file
 * was compiled with, getting a preset material, evaluating one direction pair, evaluating a
 * batch, and what a deliberately bad call returns.
 *
 * Build (from an installed prefix, see the README):
 *   cc -std=c99 basic.c $(pkg-config --cflags --libs cook_torrance) -o basic
 * or from the source tree: make -C c_examples basic
 */
#include <stdio.h>
#include <stdlib.h>

#include "cook_torrance.h"

/* Prints the status of a failed call and this thread's last-error message. */
static int fail(const char *what, cook_torrance_status status) {
    char message[256];
    cook_torrance_last_error(message, sizeof message);
    fprintf(stderr, "basic: %s failed: %s (%s)\n", what, cook_torrance_status_str(status), message);
    return EXIT_FAILURE;
}

int main(void) {
    /* 1. The header and the library must agree on the ABI. A program built against one version
     *    of the header and run against an incompatible library stops here. */
    if (cook_torrance_abi_version() != COOK_TORRANCE_ABI_VERSION) {
        fprintf(stderr, "basic: library ABI %u, header ABI %u\n", cook_torrance_abi_version(),
                (unsigned)COOK_TORRANCE_ABI_VERSION);
        return EXIT_FAILURE;
    }
    printf("cook_torrance %s, ABI %u\n", cook_torrance_version_string(), cook_torrance_abi_version());

    /* 2. A material: the gold preset has measured (n, k) at 650/550/450 nm and Smith masking. */
    cook_torrance_material gold;
    cook_torrance_status status = cook_torrance_material_preset("gold", &gold);
    if (status != COOK_TORRANCE_STATUS_OK) return fail("material_preset", status);

    /* 3. One evaluation. Directions need not be unit length; l points to the light, v to the
     *    viewer. The result already includes the cosine n·l: multiply it by the light's
     *    intensity. */
    cook_torrance_vec3 n = {0.0f, 0.0f, 1.0f};
    cook_torrance_vec3 l = {0.5f, 0.0f, 1.0f};
    cook_torrance_vec3 v = {-0.5f, 0.0f, 1.0f};
    cook_torrance_rgb rgb;
    status = cook_torrance_eval(&gold, n, l, v, &rgb);
    if (status != COOK_TORRANCE_STATUS_OK) return fail("eval", status);
    printf("gold, mirror direction: %.6f %.6f %.6f\n", rgb.r, rgb.g, rgb.b);

    /* The same pair in the lecture's form is pi times the physical value. */
    cook_torrance_material lecture = gold;
    lecture.form = COOK_TORRANCE_FORM_LECTURE;
    cook_torrance_rgb lecture_rgb;
    status = cook_torrance_eval(&lecture, n, l, v, &lecture_rgb);
    if (status != COOK_TORRANCE_STATUS_OK) return fail("eval (lecture)", status);
    printf("lecture / physical: %.6f\n", lecture_rgb.g / rgb.g);

    /* 4. A batch: one call for many direction pairs, here a sweep of the light away from the
     *    mirror direction. The highlight falls off with the angle. */
    enum { COUNT = 5 };
    cook_torrance_vec3 ns[COUNT], ls[COUNT], vs[COUNT];
    cook_torrance_rgb out[COUNT];
    for (int i = 0; i < COUNT; ++i) {
        cook_torrance_vec3 li = {0.5f + 0.25f * (float)i, 0.0f, 1.0f};
        ns[i] = n;
        ls[i] = li;
        vs[i] = v;
    }
    status = cook_torrance_eval_batch(&gold, ns, ls, vs, out, COUNT);
    if (status != COOK_TORRANCE_STATUS_OK) return fail("eval_batch", status);
    for (int i = 0; i < COUNT; ++i) {
        printf("batch[%d]: %.6f %.6f %.6f\n", i, out[i].r, out[i].g, out[i].b);
    }

    /* 5. A deliberately bad call: a negative roughness. The library returns a status, leaves
     *    the output alone, and says which field was wrong. */
    gold.roughness = -0.1f;
    status = cook_torrance_eval(&gold, n, l, v, &rgb);
    char message[256];
    cook_torrance_last_error(message, sizeof message);
    printf("bad call: %s: %s\n", cook_torrance_status_str(status), message);
    return status == COOK_TORRANCE_STATUS_INVALID_MATERIAL ? EXIT_SUCCESS : EXIT_FAILURE;
}
