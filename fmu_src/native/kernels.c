/* The per-step pass over the cup nodes and the cross-shear closed form: hipwear.model.kernels
 * (_numba_integrate_py, the same arithmetic node by node), hipwear.model.kinematics.step_matrix and
 * hipwear.model.cross_shear.
 *
 * The pass is cut in two, as the Python core's numpy path is: the nodes a step loads and their
 * pressure (hw_patch_nodes, hw_nodes_pressure; once a step, shared by the rim rule and every sub-step),
 * then the rates of those nodes alone (hw_integrate_kernel). Both run four nodes a vector where they
 * can (hw_vector.h: the scan for loaded nodes, the rates of four neighbours, the power-law pressure's
 * pow), the mesh's basis stored a row a component for it; each lane does the scalar code's operations
 * in its order, so the vectors change no bit. The pow is the core's own (below, within a few 1e-15 of
 * the C library's); every other operation is the Python core's, in its order, and the sums over nodes
 * run in node order. */
#include <math.h>
#include <string.h>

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

/* ---- b^e for many b at once (the power-law pressure's shape): exp(e log b) with the logarithm by
 * atanh's series on [sqrt(1/2), sqrt(2)) and the exponential by Taylor's series on |x| <= ln 2 / 2,
 * ln 2 split in two so that k ln 2 is exact (hw_vector.h). Every operation is IEEE double arithmetic
 * without fused multiply-add, four values a vector and four vectors at a time, so that the bits are
 * the same on every platform and every vector width (x86_64 runs the AVX2 copy where the processor
 * has it, the baseline's elsewhere). Relative error against the C library's pow: at most
 * 1e-15 (1 + |e ln b|), a few 1e-15 (tests/test_native_core.py); a value whose |e ln b| > HW_POW_RANGE,
 * whose b is not in [2^-1000, 1], or that is not finite, is computed by the C library's pow instead;
 * exponents 1 and 1/2 (the elastic foundation's and Hertz's) are exact. Compilers without GNU C's
 * vector extensions (MSVC) use the C library's pow for every value. */
#define HW_POW_RANGE 40.0
#define HW_POW_BLOCK 16
static const double LN2_HI = 0x1.62e42fefa3800p-1, LN2_LO = 0x1.ef35793c7673p-45;

#if defined(__GNUC__) || defined(__clang__)
typedef double hw_vd __attribute__((vector_size(32)));
typedef long long hw_vl __attribute__((vector_size(32)));
typedef double hw_vdu __attribute__((vector_size(32), aligned(8), may_alias));   /* at any double's address */
typedef long long hw_vlu __attribute__((vector_size(32), aligned(8), may_alias));
#define HW_LOAD(p) (*(const hw_vdu *)(p))
#define HW_STORE(p, v) (*(hw_vdu *)(p) = (v))
#define HW_SEL(m, a, b) ((hw_vd)(((m) & (hw_vl)(a)) | (~(m) & (hw_vl)(b))))
#define HW_EACH _Pragma("GCC unroll 4") for (int u = 0; u < HW_POW_BLOCK / 4; u++)
#define HW_VECTORS 1

#if defined(__has_builtin)
#if __has_builtin(__builtin_elementwise_sqrt)
#define HW_ELEMENTWISE_SQRT 1   /* clang's vector sqrt, correctly rounded lane by lane */
#endif
#endif
#if defined(HW_ELEMENTWISE_SQRT)
#define HW_VSQRT(out, x) ((out) = __builtin_elementwise_sqrt(x))
#else
#define HW_VSQRT(out, x) do { for (int t_ = 0; t_ < 4; t_++) (out)[t_] = sqrt((x)[t_]); } while (0)   /* lane by lane */
#endif
/* one node's rates, h times, into integrals (6 x n): kernels._numba_integrate_py's body */
static inline void node_rates(const double *basis, const double y[27], double p, int weighting, int relative,
                              double friction, double h, int i, int n, double *integrals) {
    const double *b = basis + i;   /* row k: b[k n] */
    double v1 = b[3 * n] * y[3 * 3 + 1], v2 = b[3 * n] * y[3 * 3 + 2];
    for (int k = 4; k < 9; k++) {   /* hipwear.model.kernels.step_columns' order */
        v1 += b[(size_t)k * n] * y[k * 3 + 1];
        v2 += b[(size_t)k * n] * y[k * 3 + 2];
    }
    int in_contact = p > 0.0;
    double speed = sqrt(v1 * v1 + v2 * v2);
    double w;
    if (weighting == HW_WEIGHT_SIMPLIFIED) w = (relative || in_contact) ? 1.0 : 0.0;
    else if (weighting == HW_WEIGHT_PRESSURE) w = p;
    else w = friction * p;
    double inv = speed > 0.0 ? w / speed : 0.0;
    integrals[i] += h * (p * speed);
    if (in_contact) integrals[n + i] += h * speed;
    integrals[2 * n + i] += h * p;
    double iv1 = inv * v1;
    integrals[3 * n + i] += h * (iv1 * v1);
    integrals[4 * n + i] += h * (iv1 * v2);
    integrals[5 * n + i] += h * (inv * v2 * v2);
}

#define HW_VEC(name) name##_baseline
#include "hw_vector.h"
#undef HW_VEC

#if defined(__x86_64__) && (defined(__clang__) || __GNUC__ >= 8)
#define HW_AVX2 1
#include <cpuid.h>
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
#define HW_VEC(name) name##_avx2
#if !defined(HW_ELEMENTWISE_SQRT)
#undef HW_VSQRT
#define HW_VSQRT(out, x) ((out) = (hw_vd)__builtin_ia32_sqrtpd256(x))   /* GCC's vsqrtpd */
#endif
#include "hw_vector.h"
#undef HW_VEC
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

/* whether the processor and the operating system run AVX2 (cpuid's feature bits and the OS's saved
 * vector state, xgetbv); asked of the processor itself, not of a compiler's run-time library */
static int has_avx2(void) {
    unsigned a, b, c, d, lo, hi;
    if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 27)) || !(c & (1u << 28))) return 0;   /* OSXSAVE, AVX */
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    if ((lo & 6u) != 6u || __get_cpuid_max(0, NULL) < 7) return 0;   /* the OS saves the XMM and YMM state */
    __cpuid_count(7, 0, a, b, c, d);
    return (b >> 5) & 1u;
}
#define HW_PICK(path, name) ((path) == 2 ? name##_avx2 : name##_baseline)
#else
#define HW_PICK(path, name) name##_baseline
#endif
#endif

/* which copy of the vector blocks runs: want 0 the processor's best, 1 the baseline, 2 AVX2; returns the
 * copy (0: the one asked for is not here; 1 with no vector blocks at all, the scalar code's). Asked once
 * an accumulator (hw_setup.vector_path): cpuid is slow in a virtual machine. */
int hw_vector_path(int want) {
#if defined(HW_AVX2)
    int avx2 = want != 1 && has_avx2();
#else
    int avx2 = 0;
#endif
    if (want == 1) return 1;
    if (want == 2) return avx2 ? 2 : 0;
    return avx2 ? 2 : 1;
}

void hw_pow_shape_path(const double *base, int n, double e, double *out, int path) {
    if (e == 1.0 || e == 0.5) {   /* exact, as numpy's power takes them */
        for (int j = 0; j < n; j++) out[j] = e == 1.0 ? base[j] : sqrt(base[j]);
        return;
    }
#if defined(HW_VECTORS)
    double pad[HW_POW_BLOCK], res[HW_POW_BLOCK];
    long long flag[HW_POW_BLOCK];
    for (int j = 0; j < n; j += HW_POW_BLOCK) {
        int len = n - j < HW_POW_BLOCK ? n - j : HW_POW_BLOCK;
        const double *in = base + j;
        if (len < HW_POW_BLOCK) {
            for (int t = 0; t < HW_POW_BLOCK; t++) pad[t] = t < len ? base[j + t] : 1.0;
            in = pad;
        }
        int bad = HW_PICK(path, pow_block)(in, e, res, flag);
        for (int t = 0; t < len; t++) out[j + t] = bad && flag[t] ? pow(base[j + t], e) : res[t];
    }
#else
    for (int j = 0; j < n; j++) out[j] = pow(base[j], e);
#endif
}

/* node i at cos psi = c from the load, loaded (c > cos psi_max): its place in the list and the base of its
 * pressure's shape, unless the power law's base is not above 0; returns the nodes listed */
static int add_node(hw_contact_nodes *out, int k, int i, double c, int shape, double cos_max, double s2max) {
    double base = shape == HW_SHAPE_POWER ? 1.0 - (1.0 - c * c) / s2max : c - cos_max;
    if (shape == HW_SHAPE_POWER && !(base > 0.0)) return k;
    out->index[k] = i;
    out->shape[k] = base;
    return k + 1;
}

static void run_parts(const hw_parallel *par, hw_job_fn job, void *ctx) {
    if (par && par->run && par->parts > 1) par->run(par->pool, job, ctx);
    else job(ctx, 0, 1);
}

static int part_start(int n, int part, int parts) { return (int)((long long)n * part / parts); }

typedef struct {
    const hw_mesh *m;
    const double *u;
    int shape, path;
    double cos_max, s2max, exponent;
    hw_contact_nodes *out;
    int count[HW_MAX_PARTS];
} scan_job;

/* one part's nodes [a, b): its loaded nodes listed from place a on (a part of b - a nodes lists at most
 * b - a) */
static void scan_part(void *ctx, int part, int parts) {
    scan_job *job = ctx;
    const hw_mesh *m = job->m;
    const double *u = job->u;
    int n = m->n, a = part_start(n, part, parts), b = part_start(n, part + 1, parts), k = a, i = a;
    hw_contact_nodes *out = job->out;
#if defined(HW_VECTORS)
    k = HW_PICK(job->path, scan_range)(m->basis, n, a, (b - a) / 4, u, job->shape, job->cos_max, job->s2max,
                                       out->index, out->shape, k);
    i = a + (b - a) / 4 * 4;
#endif
    for (; i < b; i++) {
        const double *nn = m->normal + 3 * i;
        double c = nn[0] * u[0] + nn[1] * u[1] + nn[2] * u[2];
        if (c > job->cos_max) k = add_node(out, k, i, c, job->shape, job->cos_max, job->s2max);
    }
    job->count[part] = k - a;
}

/* one part's pow: the joined list's places [a, b) (the parts share the loaded nodes evenly) */
static void pow_part(void *ctx, int part, int parts) {
    scan_job *job = ctx;
    int a = part_start(job->out->n, part, parts), b = part_start(job->out->n, part + 1, parts);
    hw_pow_shape_path(job->out->shape + a, b - a, job->exponent, job->out->shape + a, job->path);
}

/* The nodes an analytic patch loads (cos psi > cos psi_max about u, and for the power law a base
 * 1 - sin^2 psi / sin^2 psi_max above 0), in node order, with the shape of their pressure: base^exponent
 * (power law), or cos psi - cos psi_max (linear); hw_nodes_pressure turns it into pressure. The parts'
 * lists are joined in node order. */
void hw_patch_nodes(const hw_mesh *m, const double u[3], int shape, double cos_max, double s2max, double exponent,
                    int path, const hw_parallel *par, hw_contact_nodes *out) {
    scan_job job = {m, u, shape, path, cos_max, s2max, exponent, out, {0}};
    int parts = par && par->run && par->parts > 1 ? par->parts : 1;
    run_parts(par, scan_part, &job);
    int k = job.count[0];
    for (int part = 1; part < parts; part++) {
        int a = part_start(m->n, part, parts), c = job.count[part];
        memmove(out->index + k, out->index + a, sizeof(int) * (size_t)c);
        memmove(out->shape + k, out->shape + a, sizeof(double) * (size_t)c);
        k += c;
    }
    out->n = k;
    if (shape == HW_SHAPE_POWER) run_parts(par, pow_part, &job);
}

/* the loaded nodes' pressure [Pa] for the patch's p_max */
void hw_nodes_pressure(hw_contact_nodes *cn, int shape, double p_max, double cos_max) {
    for (int j = 0; j < cn->n; j++)
        cn->p[j] = hw_shape_pressure(shape, p_max, cn->shape[j], cos_max);
}

/* the nodes a field model loads (p > 0), in node order */
void hw_field_nodes(const double *field_p, int n, hw_contact_nodes *out) {
    int k = 0;
    for (int i = 0; i < n; i++)
        if (field_p[i] > 0.0) {
            out->index[k] = i;
            out->p[k] = field_p[i];
            k++;
        }
    out->n = k;
}

typedef struct {
    const hw_mesh *m;
    const double *y;
    const hw_contact_nodes *cn;
    int weighting, relative, path;
    double friction, h;
    double *integrals;
} rates_job;

/* one part's rates: the list's places [a, b) (the nodes [a, b) where the cross-shear is relative) */
static void rates_part(void *ctx, int part, int parts) {
    const rates_job *job = ctx;
    const hw_contact_nodes *cn = job->cn;
    int n = job->m->n;
    const double *basis = job->m->basis;
    if (job->relative) {
        int a = part_start(n, part, parts), b = part_start(n, part + 1, parts), lo = 0, hi = cn->n;
        while (lo < hi) {   /* the first listed node at or after a */
            int mid = lo + (hi - lo) / 2;
            if (cn->index[mid] < a) lo = mid + 1;
            else hi = mid;
        }
        for (int i = a, j = lo; i < b; i++) {
            double p = j < cn->n && cn->index[j] == i ? cn->p[j++] : 0.0;
            node_rates(basis, job->y, p, job->weighting, 1, job->friction, job->h, i, n, job->integrals);
        }
        return;
    }
    int a = part_start(cn->n, part, parts), b = part_start(cn->n, part + 1, parts);
#if defined(HW_VECTORS)
    HW_PICK(job->path, rates_range)(basis, n, cn->index, cn->p, a, b, job->y, job->weighting, job->friction, job->h,
                                    job->integrals);
#else
    for (int j = a; j < b; j++)
        node_rates(basis, job->y, cn->p[j], job->weighting, 0, job->friction, job->h, cn->index[j], n, job->integrals);
#endif
}

/* Add h * rates to integrals (6 x n) in place for the loaded nodes cn (every node where the
 * cross-shear is relative: sliding counts out of contact too), four neighbouring nodes at a time where
 * they are, the parts side by side (par); return the contact area [m^2]; carried = the pressure's
 * resultant [N], both summed after, in node order. */
double hw_integrate_kernel(const hw_mesh *m, const double y[27], const hw_contact_nodes *cn, int weighting,
                           int relative, double friction, double h, int path, const hw_parallel *par,
                           double *integrals, unsigned char *touched, double carried[3]) {
    rates_job job = {m, y, cn, weighting, relative, path, friction, h, integrals};
    run_parts(par, rates_part, &job);
    double total_area = 0.0, cx = 0.0, cy = 0.0, cz = 0.0;
    for (int j = 0; j < cn->n; j++) {
        double p = cn->p[j];
        if (!(p > 0.0)) continue;
        int i = cn->index[j];
        touched[i] = 1;
        double a = m->area[i];
        const double *nn = m->normal + 3 * i;
        total_area += a;
        cx += p * a * nn[0];
        cy += p * a * nn[1];
        cz += p * a * nn[2];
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
