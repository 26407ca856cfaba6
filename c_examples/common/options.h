/* options.h — parsing numeric command-line values strictly: a whole value, in range. */
#ifndef CT_EXAMPLES_OPTIONS_H
#define CT_EXAMPLES_OPTIONS_H

/* Parses a whole decimal integer in [lo, hi] into *out; 0 (and *out untouched) otherwise. */
int parse_int(const char *s, int lo, int hi, int *out);

/* Parses a whole finite float into *out; 0 (and *out untouched) otherwise. */
int parse_float(const char *s, float *out);

#endif
