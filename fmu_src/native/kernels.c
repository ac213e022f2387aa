/* The per-step pass over the cup nodes and the cross-shear closed form: hipwear.model.kernels
 * (_numba_integrate_py, the same arithmetic), hipwear.model.kinematics.step_matrix and
 * hipwear.model.cross_shear. */
#include <math.h>

#include "hw_model.h"

/* kinematics.step_matrix: (9 x 3) Y, row-major, such that basis (n x 9) @ Y = [cos psi, v.t1, v.t2] */
void hw_step_matrix(const double u[3], const double omega[3], const double g[3], double r, double y[27]) {
    for (int k = 0; k < 27; k++) y[k] = 0.0;
    for (int k = 0; k < 3; k++) {
        y[k * 3 + 0] = u[k];
        y[(3 + k) * 3 + 1] = -g[k];
        y[(6 + k) * 3 + 1] = -r * omega[k];
        y[(3 + k) * 3 + 2] = r * omega[k];
        y[(6 + k) * 3 + 2] = -g[k];
    }
}

/* Add h * rates to integrals (6 x n) in place; return the contact area [m^2]; carried = the
 * pressure's resultant [N]. field_p: a field model's nodal pressure (else the patch's shape). */
double hw_integrate_kernel(const hw_mesh *m, const double y[27], int shape, double p_max, double cos_max,
                           double s2max, double exponent, int loaded, int weighting, int relative, double friction,
                           double h, const double *field_p, double *integrals, unsigned char *touched,
                           double carried[3]) {
    int n = m->n;
    double total_area = 0.0, cx = 0.0, cy = 0.0, cz = 0.0;
    double *ia = integrals, *is = integrals + n, *ip = integrals + 2 * n;
    double *i11 = integrals + 3 * n, *i12 = integrals + 4 * n, *i22 = integrals + 5 * n;
    for (int i = 0; i < n; i++) {
        const double *b = m->basis + 9 * i;
        int inside;
        double p = 0.0;
        if (field_p) {
            p = field_p[i];
            inside = p > 0.0;
        } else {
            double c = b[0] * y[0] + b[1] * y[3] + b[2] * y[6];
            inside = loaded && c > cos_max;
            if (inside) {
                if (shape == HW_SHAPE_POWER) {
                    double base = 1.0 - (1.0 - c * c) / s2max;
                    if (base > 0.0) p = p_max * pow(base, exponent);
                } else {
                    p = p_max * (c - cos_max) / (1.0 - cos_max);
                }
            }
        }
        if (!inside && !relative) continue;
        double v1 = b[3] * y[3 * 3 + 1], v2 = b[3] * y[3 * 3 + 2];
        for (int k = 4; k < 9; k++) {   /* hipwear.model.kernels.step_columns' order */
            v1 += b[k] * y[k * 3 + 1];
            v2 += b[k] * y[k * 3 + 2];
        }
        int in_contact = p > 0.0;
        double speed = sqrt(v1 * v1 + v2 * v2);
        double w;
        if (weighting == HW_WEIGHT_SIMPLIFIED) w = (relative || in_contact) ? 1.0 : 0.0;
        else if (weighting == HW_WEIGHT_PRESSURE) w = p;
        else w = friction * p;
        double inv = speed > 0.0 ? w / speed : 0.0;
        ia[i] += h * (p * speed);
        if (in_contact) {
            is[i] += h * speed;
            touched[i] = 1;
            double a = m->area[i];
            const double *nn = m->normal + 3 * i;
            total_area += a;
            cx += p * a * nn[0];
            cy += p * a * nn[1];
            cz += p * a * nn[2];
        }
        ip[i] += h * p;
        double iv1 = inv * v1;
        i11[i] += h * (iv1 * v1);
        i12[i] += h * (iv1 * v2);
        i22[i] += h * (inv * v2 * v2);
    }
    carried[0] = cx;
    carried[1] = cy;
    carried[2] = cz;
    return total_area;
}

/* cross_shear.cross_shear: CS = lambda_min / trace(M) of the 2x2 tensor, 0 where M vanishes */
double hw_cross_shear(double m11, double m12, double m22) {
    double half_tr = 0.5 * (m11 + m22);
    double rad = hypot(0.5 * (m11 - m22), m12);
    double lmin = half_tr - rad, lmax = half_tr + rad, tr = lmin + lmax;
    if (!(tr > 0.0)) return 0.0;
    double cs = lmin / tr;
    cs = cs < 0.0 ? 0.0 : (cs > 0.5 ? 0.5 : cs);
    return cs < HW_CS_ROUNDING_FLOOR ? 0.0 : cs;   /* one sliding direction: rounding, set to 0 */
}
