/* embree.c — see embree.h. */
#include "embree.h"

#include <math.h>

/* The one place a ray is set up. */
static void ray_init(struct RTCRay *r, vec3 origin, vec3 dir, float tnear, float tfar) {
    r->org_x = origin.x; r->org_y = origin.y; r->org_z = origin.z;
    r->dir_x = dir.x; r->dir_y = dir.y; r->dir_z = dir.z;
    r->tnear = tnear; r->tfar = tfar; r->time = 0.0f;
    r->mask = 0xFFFFFFFFu; r->id = 0; r->flags = 0;
}

int ray_hit(RTCScene scene, vec3 origin, vec3 dir, float tnear, struct RTCRayHit *hit) {
    ray_init(&hit->ray, origin, dir, tnear, INFINITY);
    hit->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    hit->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
#if RTC_VERSION_MAJOR >= 4
    rtcIntersect1(scene, hit, NULL);
#else
    struct RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(scene, &context, hit);
#endif
    return hit->hit.geomID != RTC_INVALID_GEOMETRY_ID;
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
