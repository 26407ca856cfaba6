/* scene.c — the three scenes: a grid of spheres on a checkered ground, a mesh from an OBJ file
 * on the same ground, and the white furnace. */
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


uint32_t material_of(const scene *s, unsigned geom, unsigned prim, vec3 p) {
    if (geom == s->spheres_geom) return prim;
    if (geom == s->mesh_geom) return s->mesh_material;
    return ((int)floorf(p.x) + (int)floorf(p.z)) & 1 ? s->ground_light : s->ground_dark;
}

