/* embree.c — see embree.h. */
#include "embree.h"

#include <math.h>
#include <stdio.h>

/* The one place a ray is set up. */
static void ray_init(struct RTCRay *r, vec3 origin, vec3 dir, float tnear, float tfar) {
    r->org_x = origin.x; r->org_y = origin.y; r->org_z = origin.z;
    r->dir_x = dir.x; r->dir_y = dir.y; r->dir_z = dir.z;
    r->tnear = tnear; r->tfar = tfar; r->time = 0.0f;
    r->mask = 0xFFFFFFFFu; r->id = 0; r->flags = 0;
}

/* The hit record Embree writes. Embree 4.3 appended instPrimID[RTC_MAX_INSTANCE_LEVEL_COUNT]
 * to RTCHit in libraries built with instance arrays, so such a library writes past the end of
 * the RTCRayHit that older 4.x headers (or headers of a build without them) declare: into the
 * caller's stack. Tracing into a record with room for it keeps the demo correct on every 4.x
 * library, whatever headers it was compiled with; the fields it reads come before. */
typedef struct {
    struct RTCRayHit rh;
    unsigned int inst_prim_id[RTC_MAX_INSTANCE_LEVEL_COUNT];
} hit_record;

int ray_hit(RTCScene scene, vec3 origin, vec3 dir, float tnear, struct RTCRayHit *hit) {
    hit_record record;
    ray_init(&record.rh.ray, origin, dir, tnear, INFINITY);
    record.rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    record.rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
#if RTC_VERSION_MAJOR >= 4
    rtcIntersect1(scene, &record.rh, NULL);
#else
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(scene, &context, &record.rh);
#endif
    *hit = record.rh;
    return hit->hit.geomID != RTC_INVALID_GEOMETRY_ID;
}

int embree_version_check(RTCDevice device, char *text, size_t len) {
    long library = (long)rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION);
    snprintf(text, len, "Embree library %ld.%ld.%ld, headers %s", library / 10000,
             library / 100 % 100, library % 100, RTC_VERSION_STRING);
    return library / 10000 == RTC_VERSION_MAJOR && library >= RTC_VERSION;
}

int ray_blocked(RTCScene scene, vec3 origin, vec3 dir, float far) {
    struct RTCRay r;
    ray_init(&r, origin, dir, 1e-3f, far);
#if RTC_VERSION_MAJOR >= 4
    rtcOccluded1(scene, &r, NULL);
#else
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcOccluded1(scene, &context, &r);
#endif
    return r.tfar < 0.0f; /* Embree sets tfar to -inf on a hit */
}
