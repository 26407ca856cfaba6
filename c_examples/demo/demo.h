/* demo.h — what the parts of the Embree demo share: its options, the scene, the camera and the
 * renderer's state. main.c tells the story; each part is in the file its name says. */
#ifndef CT_DEMO_H
#define CT_DEMO_H

#include <pthread.h>
#include <stdint.h>
#include <stdio.h>

#include "cook_torrance.h"
#include "embree.h"
#include "obj.h"
#include "rng.h"
#include "vec.h"

/* The program's name in its messages. */
#define DEMO "embree_demo"

/* ---- cli.c: the options. */

typedef struct {
    int width, height, spp, threads, bounces;
    float exposure;
    const char *out;
    const char *scene; /* "spheres", "textured", "furnace" or a path to an .obj file */
    int path;          /* --mode path: a path tracer with importance sampling */
    int describe;      /* print the scene layout in pixels and exit */
} options;

/* Reads the options into *o (defaults for the rest); prints usage and returns 0 on a bad one.
 * --help prints usage and exits. */
int parse_options(int argc, char **argv, options *o);

/* ---- scene.c: Embree geometry plus, per hit, a shading point: a material of the table and
 * the parameters its textures give it. */

/* The sphere grid: a column per preset, a row per roughness. Row TOG_ROW, in front and set
 * apart, is the TOG 1982 row; the others go back from m = 0.05. */
enum { COLUMNS = 7, ROWS = 6, MAX_MATERIALS = COLUMNS * ROWS + 3, LIGHTS = 3, TOG_ROW = 0 };
/* The furnace: a column per roughness, a row per energy compensation (NONE, SCALE, LOBE). */
enum { FURNACE_COLUMNS = 4, FURNACE_ROWS = 3 };
extern const char *const column_presets[COLUMNS];
extern const float row_roughness[ROWS];

typedef struct { vec3 position; rgb intensity; } light;

/* What a hit hands cook_torrance: its frame and its own parameters. The hits API reads these
 * records in place: each stream of a cook_torrance_hits points at one field of the first
 * record, with stride sizeof(shading_point) (see hits_of in render.c). */
typedef struct {
    vec3 n, t, l, v;             /* normal, tangent, towards the light, towards the viewer */
    uint32_t material;           /* index into scene.materials */
    float roughness, roughness_y; /* the material's, or its textures' at the hit */
    rgb diffuse;
} shading_point;

typedef struct {
    RTCDevice device;
    RTCScene scene;
    char embree_version[64]; /* "Embree library 4.4.0, headers 4.2.0" */
    unsigned ground_geom, spheres_geom, mesh_geom;
    cook_torrance_material materials[MAX_MATERIALS];
    unsigned material_count;
    unsigned ground_material, mesh_material;
    int ground_map;            /* the ground's roughness and colour follow a procedural map */
    float *sphere_data;        /* x, y, z, radius per sphere; sphere k has material k */
    const char *sphere_names[MAX_MATERIALS];
    unsigned sphere_count;
    const float *mesh_normals; /* 3 floats per corner, for smooth shading */
    light lights[LIGHTS];
    unsigned light_count;
    rgb ambient;
    int uniform_sky; /* the furnace: radiance 1 from every direction */
    vec3 eye, look_at;
    float fov_y;
} scene;

/* Builds the scene the options ask for (`m`: the mesh of an OBJ scene, else NULL); 0 on
 * failure, after printing why. release_scene frees what it built, even partly. */
int build_scene(scene *s, const options *o, mesh *m);
void release_scene(scene *s);

/* The sky seen in direction d: a gradient from a pale horizon to a blue zenith, or the
 * furnace's uniform white. */
rgb sky(const scene *s, vec3 d);

/* The textured ground's puddle map: 1 where ground point p is wet, 0 where it is dry. */
float wetness(vec3 p);

/* The shading point of a hit at p with normal n on primitive `prim` of geometry `geom`: its
 * material, the tangent of its parametrization and its textured parameters (n and v are left
 * to the caller). */
void surface_at(const scene *s, unsigned geom, unsigned prim, vec3 p, vec3 n, shading_point *out);

/* ---- camera.c */

typedef struct { vec3 eye, forward, right, up; float tan_half_y, aspect; } camera;

camera make_camera(const scene *s, const options *o);
/* The direction through picture position (px, py) in pixels, top-left origin. */
vec3 camera_ray(const camera *c, const options *o, float px, float py);
/* Where world point p lands in the picture (pixels). */
void project(const camera *c, const options *o, vec3 p, float *px, float *py);

/* ---- render.c: threads take tiles; within a tile, every pass traces one sample per pixel,
 * and the hits of a pass are shaded together, one cook_torrance call per light. */

enum { TILE = 16, TILE_PIXELS = TILE * TILE };

typedef struct {
    const scene *s;
    const options *o;
    camera cam;
    float *image; /* width * height * 3 */
    pthread_mutex_t lock;
    int next_tile, tiles, tiles_done;
    double start, last_report, wall_seconds;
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
    vec3 hit_p[TILE_PIXELS];
    shading_point hit[TILE_PIXELS];
    /* The shading points handed to cook_torrance in one call (the lit hits of one light, say),
     * the pixel each came from, and what came back. */
    shading_point batch[TILE_PIXELS];
    uint32_t batch_slot[TILE_PIXELS];
    rgb batch_out[TILE_PIXELS], batch_scale[TILE_PIXELS];
    /* Path tracing: the MIS weight a ray that escapes to the sky gets, the density with which
     * the sky sampler would have chosen its direction, the random numbers of BRDF sampling, the
     * BRDF's densities and samples. */
    float miss_weight[TILE_PIXELS], sky_pdf[TILE_PIXELS], batch_u[3 * TILE_PIXELS];
    float batch_pdf[TILE_PIXELS];
    cook_torrance_sample_result batch_samples[TILE_PIXELS];
    unsigned long long primary_rays, shadow_rays, bounce_rays, evaluations;
    double embree_seconds, shading_seconds;
} tile_state;

/* The streams of the records at `points`: every field of shading_point, and
 * `u` (3 floats per point) when not NULL. */
cook_torrance_hits hits_of(const shading_point *points, const float *u);

/* Renders the picture into job->image with o->threads threads; 0 on failure. */
int render(render_job *job);

/* Shades the live hits of a pass with the point lights, one batched call per light. */
int shade_lights(render_job *job, tile_state *t, int count);

/* ---- direct.c: the lecture's direct lighting, with mirror bounces. */

/* The ambient term I_a R_a of the live hits. */
void direct_ambient(render_job *job, tile_state *t, int count);
/* Continues the live paths on specular materials as blurred mirror reflections. */
int direct_bounce(render_job *job, tile_state *t, int count, rng *rngs);

/* ---- path.c: a path tracer with importance sampling. */

/* Next-event estimation of the sky, weighted by MIS against BRDF sampling. */
int path_sample_sky(render_job *job, tile_state *t, int count, rng *rngs);
/* The next segment of every live path, sampled from the BRDF; Russian roulette after the
 * second bounce. */
int path_sample_brdf(render_job *job, tile_state *t, int count, rng *rngs, int depth);

/* ---- describe.c: the test oracle. */

/* Prints where each sphere and its shadows land in the picture. */
void describe(const scene *s, const options *o, const camera *c);

/* ---- main.c */

/* Whether a cook_torrance call succeeded; prints its last error if not. */
int ok(cook_torrance_status status);

#endif
