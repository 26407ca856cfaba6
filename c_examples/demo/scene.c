/* scene.c — the four scenes: a grid of spheres on a checkered ground, a mesh from an OBJ file
 * on the same ground, brushed metals on a ground of puddles (both textured per hit), and the
 * white furnace. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "demo.h"

const char *const column_presets[COLUMNS] = {"gold", "copper", "silver", "aluminium",
                                             "chromium", "plastic", "glass"};
const float row_roughness[ROWS] = {0.2f, 0.05f, 0.1f, 0.2f, 0.35f, 0.6f};

static void embree_error(void *user, enum RTCError code, const char *message) {
    (void)user;
    fprintf(stderr, DEMO ": Embree error %d: %s\n", (int)code, message);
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
            s->sphere_names[k] = column_presets[col];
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

/* Sphere k of the textured scene: a preset, its roughness along the tangent and the
 * bitangent, where it stands. */
static int add_sphere(scene *s, float *buffer, unsigned k, const char *name, const char *preset_name,
                      float m_x, float m_y, const float where[4]) {
    cook_torrance_material *m = &s->materials[k];
    if (!preset(preset_name, m)) return 0;
    m->distribution = COOK_TORRANCE_DISTRIBUTION_GGX;
    m->masking = COOK_TORRANCE_MASKING_SMITH;
    m->roughness = m_x;
    m->roughness_y = m_y;
    s->sphere_names[k] = name;
    memcpy(buffer + 4 * k, where, 4 * sizeof(float));
    memcpy(s->sphere_data + 4 * k, where, 4 * sizeof(float));
    return 1;
}

/* The textured scene: three GGX metal spheres on a ground of puddles. The outer two are
 * brushed aluminium, their tangent along the circles of latitude (see surface_at): the left
 * one is rough along them (m = 0.4 along t, 0.05 across), the right one across them; between
 * them an isotropic gold of m = 0.14, about the geometric mean. One key light and a fill. */
static int build_textured(scene *s) {
    static const float where[3][4] = {{-1.9f, 0.8f, 1.2f, 0.8f}, {0.0f, 0.8f, 1.2f, 0.8f}, {1.9f, 0.8f, 1.2f, 0.8f}};
    s->sphere_count = 3;
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    float *p = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), s->sphere_count);
    s->sphere_data = malloc(4 * sizeof(float) * s->sphere_count);
    int built = p && s->sphere_data &&
                add_sphere(s, p, 0, "brushed_along", "aluminium", 0.4f, 0.05f, where[0]) &&
                add_sphere(s, p, 1, "isotropic", "gold", 0.14f, 0.0f, where[1]) &&
                add_sphere(s, p, 2, "brushed_across", "aluminium", 0.05f, 0.4f, where[2]);
    if (!built) { rtcReleaseGeometry(g); return 0; }
    s->material_count = s->sphere_count;
    rtcCommitGeometry(g);
    s->spheres_geom = rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    s->ground_map = 1;
    s->eye = v3(0.0f, 2.4f, -4.6f);
    s->look_at = v3(0.0f, 0.55f, 1.2f);
    s->fov_y = 42.0f;
    return 1;
}

/* The white furnace: spheres of GGX (Smith, F = 1, no diffuse term) under a sky of radiance
 * 1 from every direction, no lights; a column per roughness, a row per energy compensation
 * (NONE at the top, SCALE, LOBE). The pixel at the centre of a sphere sees it at normal
 * incidence and shows the directional albedo E(1): 0.6878 for NONE at m = 0.5, and 1 for
 * SCALE and LOBE up to their tables' accuracy. The spheres stand far apart (radius 0.35, 1.5
 * apart), so that each sees the others only near its horizon. */
static const float furnace_roughness[FURNACE_COLUMNS] = {0.25f, 0.5f, 0.75f, 1.0f};
static const char *const furnace_modes[FURNACE_ROWS] = {"none", "scale", "lobe"};

static int build_furnace(scene *s) {
    s->sphere_count = FURNACE_COLUMNS * FURNACE_ROWS;
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    float *p = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), s->sphere_count);
    s->sphere_data = malloc(4 * sizeof(float) * s->sphere_count);
    if (!p || !s->sphere_data) { rtcReleaseGeometry(g); return 0; }
    for (unsigned row = 0; row < FURNACE_ROWS; ++row) {
        for (unsigned col = 0; col < FURNACE_COLUMNS; ++col) {
            unsigned k = row * FURNACE_COLUMNS + col;
            cook_torrance_material *m = &s->materials[k];
            if (!ok(cook_torrance_material_default(m))) { rtcReleaseGeometry(g); return 0; }
            m->distribution = COOK_TORRANCE_DISTRIBUTION_GGX;
            m->masking = COOK_TORRANCE_MASKING_SMITH;
            m->fresnel = COOK_TORRANCE_FRESNEL_ONE;
            m->roughness = furnace_roughness[col];
            m->diffuse = rgb3(0.0f, 0.0f, 0.0f);
            /* COOK_TORRANCE_MULTISCATTER_NONE, _SCALE and _LOBE are 0, 1 and 2. */
            m->multiscatter = row;
            s->sphere_names[k] = furnace_modes[row];
            float *c = s->sphere_data + 4 * k;
            c[0] = ((float)col - 0.5f * (FURNACE_COLUMNS - 1)) * 1.5f;
            c[1] = (0.5f * (FURNACE_ROWS - 1) - (float)row) * 1.5f;
            c[2] = 0.0f;
            c[3] = 0.35f;
            memcpy(p + 4 * k, c, 4 * sizeof(float));
        }
    }
    s->material_count = s->sphere_count;
    rtcCommitGeometry(g);
    s->spheres_geom = rtcAttachGeometry(s->scene, g);
    rtcReleaseGeometry(g);
    s->eye = v3(0.0f, 0.0f, -9.0f);
    s->look_at = v3(0.0f, 0.0f, 0.0f);
    s->fov_y = 30.0f;
    s->light_count = 0;
    s->uniform_sky = 1;
    return 1;
}

int build_scene(scene *s, const options *o, mesh *m) {
    char config[64];
    snprintf(config, sizeof config, "threads=%d", o->threads);
    s->device = rtcNewDevice(config);
    if (!s->device) {
        fprintf(stderr, DEMO ": cannot create an Embree device (error %d)\n", (int)rtcGetDeviceError(NULL));
        return 0;
    }
    rtcSetDeviceErrorFunction(s->device, embree_error, NULL);
    if (!embree_version_check(s->device, s->embree_version, sizeof s->embree_version)) {
        fprintf(stderr, DEMO ": %s do not go together\n", s->embree_version);
        return 0;
    }
    s->scene = rtcNewScene(s->device);
    s->spheres_geom = s->mesh_geom = s->ground_geom = RTC_INVALID_GEOMETRY_ID;
    if (!strcmp(o->scene, "furnace")) {
        if (!build_furnace(s)) return 0;
        rtcCommitScene(s->scene);
        return 1;
    }
    s->ground_geom = add_ground(s);
    int textured = !strcmp(o->scene, "textured");
    if (textured) {
        if (!build_textured(s)) return 0;
    } else if (m) {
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
    /* The ground: a grey plastic whose colour (and, in the textured scene, roughness) the
     * hits take from a procedural map (ground_at). */
    s->ground_material = s->material_count;
    cook_torrance_material *ground = &s->materials[s->material_count++];
    if (!preset("plastic", ground)) return 0;
    ground->roughness = 0.35f;
    ground->specular = rgb3(0.6f, 0.6f, 0.6f);
    /* Three point lights (intensity / distance²) and an ambient term. */
    s->lights[0].position = v3(-5.0f, 7.0f, -3.0f); s->lights[0].intensity = rgb3(60.0f, 55.0f, 48.0f);
    s->lights[1].position = v3(6.0f, 4.5f, -1.0f);  s->lights[1].intensity = rgb3(14.0f, 17.0f, 22.0f);
    s->lights[2].position = v3(1.0f, 6.0f, 11.0f);  s->lights[2].intensity = rgb3(40.0f, 40.0f, 40.0f);
    s->light_count = LIGHTS;
    if (textured) {
        /* A key light above the camera's left and a dim blue fill from the right. */
        s->lights[0].position = v3(-3.5f, 6.0f, -3.5f); s->lights[0].intensity = rgb3(70.0f, 66.0f, 60.0f);
        s->lights[1].position = v3(6.0f, 2.5f, -2.0f);  s->lights[1].intensity = rgb3(6.0f, 8.0f, 11.0f);
        s->light_count = 2;
    }
    s->ambient = rgb3(0.04f, 0.045f, 0.055f);
    rtcCommitScene(s->scene);
    return 1;
}

void release_scene(scene *s) {
    if (s->scene) rtcReleaseScene(s->scene);
    if (s->device) rtcReleaseDevice(s->device);
    free(s->sphere_data);
}

rgb sky(const scene *s, vec3 d) {
    if (s->uniform_sky) return rgb3(1.0f, 1.0f, 1.0f);
    float t = fmaxf(0.0f, d.y);
    return rgb_add(rgb_scale(rgb3(0.62f, 0.65f, 0.70f), 1.0f - t), rgb_scale(rgb3(0.16f, 0.30f, 0.62f), t));
}


static float smoothstep(float a, float b, float x) {
    float t = fminf(1.0f, fmaxf(0.0f, (x - a) / (b - a)));
    return t * t * (3.0f - 2.0f * t);
}

float wetness(vec3 p) {
    float waves = sinf(1.1f * p.x + 0.9f * sinf(0.7f * p.z)) + sinf(1.3f * p.z + 0.7f * sinf(1.2f * p.x)) +
                  0.5f * sinf(0.6f * p.x - 0.8f * p.z);
    return smoothstep(0.5f, 0.8f, 0.5f + 0.2f * waves);
}

/* The ground's textures at p. The checker: a dark and a light grey per unit square. The
 * puddles: where the ground is wet it is smooth (m = 0.03) and dark; elsewhere dry, rough
 * (m = 0.45) and sandy, with a soft shore between. */
static void ground_at(const scene *s, vec3 p, shading_point *out) {
    if (!s->ground_map) {
        int light = ((int)floorf(p.x) + (int)floorf(p.z)) & 1;
        out->diffuse = light ? rgb3(0.55f, 0.55f, 0.52f) : rgb3(0.22f, 0.22f, 0.24f);
        return;
    }
    float wet = wetness(p);
    out->roughness = 0.45f + (0.03f - 0.45f) * wet;
    out->diffuse = rgb_add(rgb_scale(rgb3(0.50f, 0.44f, 0.34f), 1.0f - wet), rgb_scale(rgb3(0.07f, 0.07f, 0.07f), wet));
}

void surface_at(const scene *s, unsigned geom, unsigned prim, vec3 p, vec3 n, shading_point *out) {
    out->material = geom == s->spheres_geom ? prim : geom == s->mesh_geom ? s->mesh_material : s->ground_material;
    const cook_torrance_material *m = &s->materials[out->material];
    out->roughness = m->roughness;
    out->roughness_y = m->roughness_y;
    out->diffuse = m->diffuse;
    /* The tangent: along the sphere's circles of latitude about the vertical axis (any
     * direction at the poles, where they shrink to a point), along x on the ground, and any
     * direction not parallel to n on a mesh. */
    out->t = v3(1.0f, 0.0f, 0.0f);
    if (geom == s->spheres_geom) {
        const float *c = s->sphere_data + 4 * prim;
        vec3 around = v3(-(p.z - c[2]), 0.0f, p.x - c[0]);
        if (dot(around, around) > 1e-8f * c[3] * c[3]) out->t = around;
    } else if (geom == s->mesh_geom && fabsf(n.x) > 0.9f) {
        out->t = v3(0.0f, 1.0f, 0.0f);
    } else if (geom == s->ground_geom) {
        ground_at(s, p, out);
    }
}
