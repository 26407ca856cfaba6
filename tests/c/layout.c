/* Prints the size, alignment and field offsets of every type of cook_torrance.h, one
 * "name value" per line, for tests/abi.rs to compare with the Rust side. */
#include <stdalign.h>
#include <stddef.h>
#include <stdio.h>

#include "cook_torrance.h"

#define SIZE(T) printf("sizeof %s %zu\nalignof %s %zu\n", #T, sizeof(T), #T, (size_t)alignof(T))
#define FIELD(T, f) printf("offsetof %s.%s %zu\n", #T, #f, offsetof(T, f))

int main(void) {
    SIZE(cook_torrance_status);
    SIZE(cook_torrance_vec3);
    FIELD(cook_torrance_vec3, x); FIELD(cook_torrance_vec3, y); FIELD(cook_torrance_vec3, z);
    SIZE(cook_torrance_rgb);
    FIELD(cook_torrance_rgb, r); FIELD(cook_torrance_rgb, g); FIELD(cook_torrance_rgb, b);
    SIZE(cook_torrance_material);
    /* One FIELD(cook_torrance_material, name) per field, from Material::FIELDS (tests/abi.rs
     * passes them with -D), so that a new field needs no edit here. */
    MATERIAL_FIELDS
    SIZE(cook_torrance_terms);
    FIELD(cook_torrance_terms, n_dot_l); FIELD(cook_torrance_terms, n_dot_v);
    FIELD(cook_torrance_terms, n_dot_h); FIELD(cook_torrance_terms, v_dot_h);
    FIELD(cook_torrance_terms, d); FIELD(cook_torrance_terms, g);
    FIELD(cook_torrance_terms, f); FIELD(cook_torrance_terms, specular);
    FIELD(cook_torrance_terms, diffuse);
    SIZE(cook_torrance_vec3_soa);
    FIELD(cook_torrance_vec3_soa, x); FIELD(cook_torrance_vec3_soa, y); FIELD(cook_torrance_vec3_soa, z);
    SIZE(cook_torrance_rgb_soa);
    FIELD(cook_torrance_rgb_soa, r); FIELD(cook_torrance_rgb_soa, g); FIELD(cook_torrance_rgb_soa, b);
    SIZE(cook_torrance_sample_result);
    FIELD(cook_torrance_sample_result, l); FIELD(cook_torrance_sample_result, weight);
    FIELD(cook_torrance_sample_result, pdf); FIELD(cook_torrance_sample_result, lobe);
    return 0;
}
