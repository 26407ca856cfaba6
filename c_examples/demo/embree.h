/* embree.h — Embree 3 or 4, whichever is installed (COOK_TORRANCE_EMBREE4 forces 4), and the
 * two ray queries of the demo written once for both. */
#ifndef CT_DEMO_EMBREE_H
#define CT_DEMO_EMBREE_H

#if defined(COOK_TORRANCE_EMBREE4)
#  include <embree4/rtcore.h>
#elif defined(__has_include)
#  if __has_include(<embree4/rtcore.h>)
#    include <embree4/rtcore.h>
#  else
#    include <embree3/rtcore.h>
#  endif
#else
#  include <embree3/rtcore.h>
#endif

#include <stddef.h>

#include "vec.h"

/* Traces the ray from `origin` along `dir`, starting at `tnear`, into *hit; whether it hit
 * anything (hit->hit.geomID, primID, Ng, u, v and hit->ray.tfar then describe the hit). */
int ray_hit(RTCScene scene, vec3 origin, vec3 dir, float tnear, struct RTCRayHit *hit);

/* Whether the segment from `origin` along `dir` up to `far` is blocked. */
int ray_blocked(RTCScene scene, vec3 origin, vec3 dir, float far);

/* Describes the library behind `device` and the headers the demo was compiled with into
 * `text`; whether they can work together (the same major version, the library not older). */
int embree_version_check(RTCDevice device, char *text, size_t len);

#endif
