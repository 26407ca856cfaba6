/* check.h — reporting failed cook_torrance calls. */
#ifndef CT_EXAMPLES_CHECK_H
#define CT_EXAMPLES_CHECK_H

#include "cook_torrance.h"

/* Whether a cook_torrance call succeeded; if not, prints "program: <last-error message>" to
 * stderr. */
int check(const char *program, cook_torrance_status status);

#endif
