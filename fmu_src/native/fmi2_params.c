/* The parameters' checks of the native HipWear.fmu (hipwear.model.parameters' ranges and choices, from the
 * generated table HW_PARAM_CHECKS): every numeric range, every choice and every name, each refusal one
 * line naming the parameter, its value and what is valid. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmi2_instance.h"

/* ---------------------------------------------------------------- parameters (hipwear.model.parameters) */
static int range_ok(const hw_param_check *c, double x) {
    return isfinite(x) && (c->low_open ? x > c->low : x >= c->low) && (c->high_open ? x < c->high : x <= c->high);
}

static void range_error(const hw_param_check *c, double x, char *err) {
    char r[64];
    hw_repr(x, r, sizeof r);
    snprintf(err, HW_MSG, "%s = %s%s%s is invalid: valid is %s", c->name, r, c->unit[0] ? " " : "", c->unit, c->range);
}

int check_range(const char *name, double x, char *err) {
    for (int k = 0; k < HW_N_PARAMS; k++) {
        const hw_param_check *c = &HW_PARAM_CHECKS[k];
        if (c->kind == HW_CHECK_RANGE && strcmp(c->name, name) == 0 && !range_ok(c, x)) {
            range_error(c, x, err);
            return -1;
        }
    }
    return 0;
}

int check_parameters(const hw_params *p, char *err) {
    char r[600];
    for (int k = 0; k < HW_N_PARAMS; k++) {
        const hw_param_check *c = &HW_PARAM_CHECKS[k];
        const char *base = (const char *)p + c->offset;
        if (c->kind == HW_CHECK_RANGE) {
            double x = *(const double *)base;
            if (!range_ok(c, x)) {
                range_error(c, x, err);
                return -1;
            }
        } else if (c->kind == HW_CHECK_CHOICE) {
            const char *x = *(const char *const *)base;
            int ok = 0;
            char list[512] = "";
            for (const char *const *q = c->choices; *q; q++) {
                ok |= strcmp(*q, x) == 0;
                size_t l = strlen(list);
                snprintf(list + l, sizeof list - l, "%s'%s'", l ? ", " : "", *q);
            }
            if (!ok) {
                hw_repr_str(x, r, sizeof r);
                snprintf(err, HW_MSG, "%s = %s is invalid: valid is one of %s", c->name, r, list);
                return -1;
            }
        } else if (c->kind == HW_CHECK_NAME) {
            const char *x = *(const char *const *)base;
            if (!x[0]) {
                snprintf(err, HW_MSG, "%s = '' is invalid: valid is a registered model name or a CSV path", c->name);
                return -1;
            }
        }
    }
    return 0;
}
