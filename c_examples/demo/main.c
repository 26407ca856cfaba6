/* main.c — the Embree demo: ray casting with Embree, shading with cook_torrance.
 *
 * The default scene is a grid of spheres on a checkered ground: each column is a preset
 * (gold, copper, silver, aluminium, chromium, plastic, glass), each row a roughness m from
 * 0.05 to 0.6 going back; the front row, set apart, repeats m = 0.2 in the TOG 1982 form,
 * whose specular term is four times the physical one. Three point lights and an ambient term
 * light it, the lecture's  I = amb + dif + k_s I_s S.  A mesh from an OBJ file can replace the
 * spheres; `--scene textured` shows brushed (anisotropic) metals on a ground whose roughness and
 * colour follow a procedural map of puddles; `--scene furnace` shows GGX spheres of F = 1 under a
 * uniform white sky, a column per roughness (0.25 to 1) and a row per energy compensation
 * (NONE, SCALE, LOBE): with --mode path the uncompensated row darkens as m grows, the others
 * stay white.
 *
 * What it shows, step by step, and where:
 *   1. an Embree device and scene, spheres as RTC_GEOMETRY_TYPE_SPHERE_POINT and triangles
 *      (scene.c; the Embree 3 / 4 differences are in embree.c),
 *   2. primary rays with stratified anti-aliasing and shadow rays (render.c), and either the
 *      lecture's direct lighting with mirror bounces weighted by the Fresnel term (direct.c) or
 *      a path tracer with importance sampling and MIS (path.c),
 *   3. shading through cook_torrance_eval_hits, _pdf_hits and _sample_hits: each hit is a
 *      shading point record (its frame, its material, its textured roughness and colour), and
 *      the records of a tile are shaded in place, in one call per light, whatever their
 *      materials (render.c, scene.c's surface_at),
 *   4. threads over tiles, with FTZ/DAZ set per thread as Embree recommends (render.c),
 *   5. the picture written by cook_torrance_image_write (.png, .exr or .hdr), and a summary
 *      of what was traced and how the time was spent.
 *
 * Build:  make -C c_examples embree_demo     (or see c_examples/CMakeLists.txt), or by hand:
 *         one cc line over every .c file of c_examples/demo and c_examples/common, with
 *         -Ic_examples/common (the README has it)
 * Run:    ./embree_demo --width 1280 --height 720 --spp 16 --out demo.png
 *
 * C99; compiles against Embree 3 (Debian's libembree-dev) and Embree 4.
 */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "demo.h"

int ok(cook_torrance_status status) { return check(DEMO, status); }

/* The summary a run prints: what was traced, how fast, where the time went, and on what. */
static void print_summary(const render_job *job, const options *o) {
    unsigned long long rays = job->primary_rays + job->shadow_rays + job->bounce_rays;
    double busy = job->embree_seconds + job->shading_seconds, wall = job->wall_seconds;
    printf("resolution %dx%d, %d spp, %d bounces, %d threads, scene %s, mode %s\n", o->width,
           o->height, o->spp, o->bounces, o->threads, o->scene, o->path ? "path" : "direct");
    printf("rays %llu (primary %llu, shadow %llu, reflection %llu), %.2f Mrays/s\n", rays,
           job->primary_rays, job->shadow_rays, job->bounce_rays, (double)rays / wall * 1e-6);
    printf("shading evaluations %llu\n", job->evaluations);
    printf("time wall %.3f s; of the threads' time, embree %.1f%%, cook_torrance %.1f%%\n", wall,
           busy > 0 ? 100.0 * job->embree_seconds / busy : 0.0,
           busy > 0 ? 100.0 * job->shading_seconds / busy : 0.0);
    printf("%s\n", job->s->embree_version);
    printf("wrote %s\n", o->out);
}

int main(int argc, char **argv) {
    options o;
    scene s;
    mesh m = {0};
    render_job job;
    int have_mesh = 0, status = EXIT_FAILURE;
    memset(&s, 0, sizeof s);
    memset(&job, 0, sizeof job);
    if (!parse_options(argc, argv, &o)) return 2;

    /* The header and the library must agree on the ABI. */
    if (cook_torrance_abi_version() != COOK_TORRANCE_ABI_VERSION) {
        fprintf(stderr, DEMO ": cook_torrance ABI %u, header %u\n", cook_torrance_abi_version(),
                (unsigned)COOK_TORRANCE_ABI_VERSION);
        return EXIT_FAILURE;
    }

    /* Step 1: the scene, with a mesh when --scene names an OBJ file. */
    if (strcmp(o.scene, "spheres") && strcmp(o.scene, "textured") && strcmp(o.scene, "furnace")) {
        char error[512] = "";
        if (!load_obj(o.scene, &m, error, sizeof error)) {
            fprintf(stderr, DEMO ": %s\n", error);
            return EXIT_FAILURE;
        }
        have_mesh = 1;
        frame_mesh(&m);
    }
    if (!build_scene(&s, &o, have_mesh ? &m : NULL)) goto done;
    job.s = &s;
    job.o = &o;
    job.cam = make_camera(&s, &o);
    if (o.describe) {
        describe(&s, &o, &job.cam);
        status = EXIT_SUCCESS;
        goto done;
    }

    /* Steps 2 to 4: render over the tiles, on every thread. */
    job.image = calloc((size_t)o.width * (size_t)o.height * 3, sizeof(float));
    if (!job.image) {
        fprintf(stderr, DEMO ": out of memory\n");
        goto done;
    }
    if (!render(&job)) goto done;

    /* Step 5: the picture, and what it took. */
    if (ok(cook_torrance_image_write(o.out, job.image, (uint32_t)o.width, (uint32_t)o.height,
                                     o.exposure))) {
        print_summary(&job, &o);
        status = EXIT_SUCCESS;
    }
done:
    free(job.image);
    release_scene(&s);
    if (have_mesh) mesh_free(&m);
    return status;
}
