/* The six built-in wear laws: hipwear.model.laws.archard and .liu (factor per node, SI).
 * Their names, order, kinds and stated ranges come from hw_generated.h (HW_LAW_*), written from
 * the Python registry; the build refuses a built-in law that has no formula here. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hw_model.h"

#define MM3_PER_N_M 1e-9
#define MPA 1e6

/* numpy.maximum: NaN propagates (C's fmax would drop it) */
static double np_maximum(double a, double b) { return (isnan(a) || isnan(b)) ? NAN : (a > b ? a : b); }

static double kang2009(double cs, double p) {    /* archard_cross_shear_pressure: k_f [m^3/(N m)] */
    return exp(-13.1 + 0.19 * log(cs) - 0.29 * p / MPA) * MM3_PER_N_M;
}

static double factor(const char *name, double cs, double p, double ra, int *known) {
    *known = 1;
    if (strcmp(name, "archard_constant") == 0) return 1.066e-6 * MM3_PER_N_M;
    if (strcmp(name, "archard_roughness") == 0) return (8.68e-6 * ra * 1e6 + 1.51e-6) * MM3_PER_N_M;
    if (strcmp(name, "archard_cross_shear") == 0) return np_maximum(3.28e-7 * log(cs) + 1.62e-6, 0.0) * MM3_PER_N_M;
    if (strcmp(name, "archard_cross_shear_pressure") == 0) return kang2009(cs, p);
    if (strcmp(name, "liu_cross_shear") == 0) return (cs <= 0.04 ? 32.0 * cs + 0.3 : 1.9 * cs + 1.6) * 1e-9;
    if (strcmp(name, "liu_cross_shear_pressure") == 0) return kang2009(cs, p) * p;
    *known = 0;
    return NAN;
}

/* WearLaw.evaluate: the factor per node, checked finite and >= 0 */
int hw_law_evaluate(int law, const double *cs, const double *p, double ra, int n, double *k, char *err) {
    const char *name = HW_LAW_NAMES[law];
    for (int i = 0; i < n; i++) {
        int known;
        double v = factor(name, cs[i], p[i], ra, &known);
        if (!known) {
            snprintf(err, HW_MSG, "wear law '%s' has no native formula: build the FMU with --runtime python", name);
            return -1;
        }
        if (!isfinite(v) || v < 0) {
            char r[40];
            hw_repr(v, r, sizeof r);
            snprintf(err, HW_MSG, "wear law '%s' factor = %s is invalid: valid is finite and >= 0 (%s)", name, r,
                     HW_LAW_UNITS[law]);
            return -1;
        }
        k[i] = v;
    }
    return 0;
}

/* the laws this file implements, for the build's check against the Python registry */
const char *const HW_NATIVE_LAWS[] = {"archard_constant", "archard_roughness", "archard_cross_shear",
                                      "archard_cross_shear_pressure", "liu_cross_shear", "liu_cross_shear_pressure",
                                      NULL};
