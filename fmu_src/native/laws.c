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

/* the laws this file implements, in the order of factor's formulas (the build checks them against the
 * Python registry) */
const char *const HW_NATIVE_LAWS[] = {"archard_constant", "archard_roughness", "archard_cross_shear",
                                      "archard_cross_shear_pressure", "liu_cross_shear", "liu_cross_shear_pressure",
                                      NULL};

/* the place of a law's formula in HW_NATIVE_LAWS, -1 where it has none (asked once a law, not a node) */
static int formula_of(const char *name) {
    for (int f = 0; HW_NATIVE_LAWS[f]; f++)
        if (strcmp(HW_NATIVE_LAWS[f], name) == 0) return f;
    return -1;
}

static double factor(int formula, double cs, double p, double ra) {
    switch (formula) {
    case 0: return 1.066e-6 * MM3_PER_N_M;                                           /* archard_constant */
    case 1: return (8.68e-6 * ra * 1e6 + 1.51e-6) * MM3_PER_N_M;                     /* archard_roughness */
    case 2: return np_maximum(3.28e-7 * log(cs) + 1.62e-6, 0.0) * MM3_PER_N_M;       /* archard_cross_shear */
    case 3: return kang2009(cs, p);                                                  /* ..._pressure */
    case 4: return (cs <= 0.04 ? 32.0 * cs + 0.3 : 1.9 * cs + 1.6) * 1e-9;           /* liu_cross_shear */
    case 5: return kang2009(cs, p) * p;                                              /* liu_cross_shear_pressure */
    default: return NAN;
    }
}

/* WearLaw.evaluate: the factor per node, checked finite and >= 0 */
int hw_law_evaluate(int law, const double *cs, const double *p, double ra, int n, double *k, char *err) {
    const char *name = HW_LAW_NAMES[law];
    int formula = formula_of(name);
    if (formula < 0) {
        snprintf(err, HW_MSG, "wear law '%s' has no native formula: build the FMU with --runtime python", name);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        double v = factor(formula, cs[i], p[i], ra);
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
