/* timing.h — wall-clock time for the examples' measurements. Include it after defining
 * _POSIX_C_SOURCE (clock_gettime). */
#ifndef CT_EXAMPLES_TIMING_H
#define CT_EXAMPLES_TIMING_H

#include <time.h>

/* Seconds on a monotonic clock. */
static inline double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#endif
