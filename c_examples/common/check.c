/* check.c — see check.h. */
#include "check.h"

#include <stdio.h>

int check(const char *program, cook_torrance_status status) {
    if (status != COOK_TORRANCE_STATUS_OK) {
        char msg[512];
        (void)cook_torrance_last_error(msg, sizeof msg);
        fprintf(stderr, "%s: %s\n", program, msg);
    }
    return status == COOK_TORRANCE_STATUS_OK;
}
