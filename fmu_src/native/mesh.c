/* Frames and the cup mesh: hipwear.model.frames and hipwear.model.mesh (CupMesh.build). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hw_model.h"

#define HW_PI 3.141592653589793

/* frames.cup_pole: unit vector from the cup centre to the pole, pelvis frame (Murray 1993) */
void hw_cup_pole(double anteversion, double inclination, int right, double out[3]) {
    double sign = right ? 1.0 : -1.0;
    double ca = cos(anteversion);
    out[0] = -sin(anteversion);
    out[1] = sign * ca * sin(inclination);
    out[2] = ca * cos(inclination);
}

/* frames.cup_frame: columns x_c (the anterior axis projected), y_c = z_c x x_c, z_c (the pole) */
void hw_cup_frame(double anteversion, double inclination, int right, double f[9]) {
    double z[3], x[3] = {1.0, 0.0, 0.0}, y[3];
    hw_cup_pole(anteversion, inclination, right, z);
    double d = x[0] * z[0] + x[1] * z[1] + x[2] * z[2];
    for (int k = 0; k < 3; k++) x[k] = x[k] - d * z[k];
    double nx = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (int k = 0; k < 3; k++) x[k] /= nx;
    y[0] = z[1] * x[2] - z[2] * x[1];
    y[1] = z[2] * x[0] - z[0] * x[2];
    y[2] = z[0] * x[1] - z[1] * x[0];
    for (int r = 0; r < 3; r++) {
        f[r * 3 + 0] = x[r];
        f[r * 3 + 1] = y[r];
        f[r * 3 + 2] = z[r];
    }
}

static int n_bands(double resolution, double coverage) {
    int n = (int)ceil(coverage / resolution - 1e-9);
    return n < 1 ? 1 : n;
}

static int band_cells(int j, double dtheta) {
    double ta = j * dtheta, tb = (j + 1) * dtheta, tm = 0.5 * (ta + tb);
    int n = (int)nearbyint(2 * HW_PI * sin(tm) / dtheta);   /* Python's round: ties to even */
    return n < 3 ? 3 : n;
}

long hw_mesh_size(double resolution, double coverage) {
    int nb = n_bands(resolution, coverage);
    double dtheta = coverage / nb;
    long n = 0;
    for (int j = 0; j < nb; j++) n += band_cells(j, dtheta);
    return n;
}

/* CupMesh.build: bands of equal polar width, cells about `resolution` wide, exact cell areas */
int hw_mesh_build(hw_mesh *m, double radius, double resolution, double anteversion, double inclination,
                  int right, double coverage, char *err) {
    memset(m, 0, sizeof *m);
    int nb = n_bands(resolution, coverage);
    double dtheta = coverage / nb;
    long n = hw_mesh_size(resolution, coverage);
    m->n = (int)n;
    m->radius = radius;
    m->coverage = coverage;
    m->normal = malloc(sizeof(double) * 3 * n);
    m->area = malloc(sizeof(double) * n);
    m->theta = malloc(sizeof(double) * n);
    m->phi = malloc(sizeof(double) * n);
    m->basis = malloc(sizeof(double) * 9 * n);
    if (!m->normal || !m->area || !m->theta || !m->phi || !m->basis) {
        hw_mesh_free(m);
        snprintf(err, HW_MSG, "mesh_resolution: not enough memory for a mesh of %ld nodes", n);
        return -1;
    }
    hw_cup_frame(anteversion, inclination, right, m->frame);
    const double *f = m->frame;
    long i = 0;
    for (int j = 0; j < nb; j++) {
        double ta = j * dtheta, tb = (j + 1) * dtheta, tm = 0.5 * (ta + tb);
        int nphi = band_cells(j, dtheta);
        double dphi = 2 * HW_PI / nphi;
        double a = pow(radius, 2.0) * (cos(ta) - cos(tb)) * dphi, st = sin(tm), ct = cos(tm);
        for (int k = 0; k < nphi; k++, i++) {
            double ph = (k + 0.5) * dphi;
            double sp = sin(ph), cp = cos(ph);
            double nl[3] = {st * cp, st * sp, ct}, t1[3] = {ct * cp, ct * sp, -st}, t2[3] = {-sp, cp, 0.0};
            m->theta[i] = tm;
            m->phi[i] = ph;
            m->area[i] = a;
            for (int r = 0; r < 3; r++) {   /* local @ frame.T */
                double nr = nl[0] * f[r * 3 + 0] + nl[1] * f[r * 3 + 1] + nl[2] * f[r * 3 + 2];
                double a1 = t1[0] * f[r * 3 + 0] + t1[1] * f[r * 3 + 1] + t1[2] * f[r * 3 + 2];
                double a2 = t2[0] * f[r * 3 + 0] + t2[1] * f[r * 3 + 1] + t2[2] * f[r * 3 + 2];
                m->normal[i * 3 + r] = nr;
                m->basis[r * n + i] = nr;
                m->basis[(3 + r) * n + i] = a1;
                m->basis[(6 + r) * n + i] = a2;
            }
        }
    }
    return 0;
}

void hw_mesh_free(hw_mesh *m) {
    free(m->normal);
    free(m->area);
    free(m->theta);
    free(m->phi);
    free(m->basis);
    memset(m, 0, sizeof *m);
}
