/* The vector blocks of kernels.c (the pow of the pressure's shape, the scan for loaded nodes, the rates
 * of four neighbouring nodes), included by kernels.c once for every instruction set it is compiled for:
 * HW_VEC(name) names each copy's functions, HW_VSQRT(out, x) that set's square root. Each lane does the
 * scalar code's operations in its order (IEEE double, no fused multiply-add), so every copy gives the
 * bits of the scalar code beside it. */
/* out[0..16) = b^e for the block b[0..16); flag[t] nonzero where lane t lies outside the range; returns
 * nonzero where any does */
static int HW_VEC(pow_block)(const double *in, double e, double *out, long long *flag) {
    enum { U = HW_POW_BLOCK / 4 };
    hw_vd b[U], k[U], m[U], s[U], z[U], r[U], y[U], n[U], x[U], q[U];
    hw_vl bad = {0, 0, 0, 0};
    HW_EACH b[u] = HW_LOAD(in + 4 * u);
    HW_EACH {   /* b = m 2^k, m in [sqrt(1/2), sqrt(2)) */
        hw_vl bits = (hw_vl)b[u];
        m[u] = (hw_vd)((bits & 0x000fffffffffffffLL) | 0x3ff0000000000000LL);
        k[u] = (hw_vd)(((bits >> 52) & 0x7ff) | 0x4330000000000000LL) - 0x1p52 - 1023.0;
        hw_vl big = m[u] > 1.4142135623730951;
        m[u] = HW_SEL(big, m[u] * 0.5, m[u]);
        k[u] = HW_SEL(big, k[u] + 1.0, k[u]);
    }
    HW_EACH {   /* log m = 2 atanh(s), s = (m - 1) / (m + 1), |s| < 0.172: terms to s^21 */
        hw_vd f = m[u] - 1.0;
        s[u] = f / (2.0 + f);
        z[u] = s[u] * s[u];
        r[u] = 1.0 / 19 + z[u] * (1.0 / 21);
    }
    static const double odd[8] = {1.0 / 17, 1.0 / 15, 1.0 / 13, 1.0 / 11, 1.0 / 9, 1.0 / 7, 1.0 / 5, 1.0 / 3};
    for (int t = 0; t < 8; t++) HW_EACH r[u] = odd[t] + z[u] * r[u];
    HW_EACH {   /* y = e log b; b^e = 2^n exp(x), x = y - n ln 2 */
        hw_vd lm = 2.0 * s[u] + (2.0 * s[u]) * (z[u] * r[u]);
        y[u] = e * (k[u] * LN2_HI + (lm + k[u] * LN2_LO));
        n[u] = (y[u] * 1.4426950408889634 + 0x1.8p52) - 0x1.8p52;
        x[u] = (y[u] - n[u] * LN2_HI) - n[u] * LN2_LO;
        q[u] = 1.0 / 6227020800.0 + x[u] * (1.0 / 87178291200.0);
    }
    static const double inv_fact[11] = {1.0 / 479001600, 1.0 / 39916800, 1.0 / 3628800, 1.0 / 362880, 1.0 / 40320,
                                        1.0 / 5040, 1.0 / 720, 1.0 / 120, 1.0 / 24, 1.0 / 6, 0.5};
    for (int t = 0; t < 11; t++) HW_EACH q[u] = inv_fact[t] + x[u] * q[u];
    HW_EACH {
        hw_vd ex = 1.0 + (x[u] + x[u] * (x[u] * q[u]));
        hw_vl scale = ((hw_vl)(n[u] + 0x1.8p52) - 0x4338000000000000LL + 1023) << 52;
        hw_vd res = ex * (hw_vd)scale;
        HW_STORE(out + 4 * u, res);
        hw_vl lane = ~((b[u] >= 0x1p-1000) & (b[u] <= 1.0) & (y[u] >= -HW_POW_RANGE) & (y[u] <= HW_POW_RANGE));
        *(hw_vlu *)(flag + 4 * u) = lane;
        bad |= lane;
    }
    return (bad[0] | bad[1] | bad[2] | bad[3]) != 0;
}

/* the nodes i..i+3: which have cos psi > cos_max about u (bit t for node i + t), their cos psi in c */
static int HW_VEC(scan_block)(const double *basis, int n, int i, const double u[3], double cos_max, double *c) {
    hw_vd b0 = HW_LOAD(basis + i), b1 = HW_LOAD(basis + n + i), b2 = HW_LOAD(basis + 2 * n + i);
    hw_vd cv = b0 * u[0] + b1 * u[1] + b2 * u[2];   /* kernels.c's nn[0] u[0] + nn[1] u[1] + nn[2] u[2] */
    hw_vl in = cv > cos_max;
    HW_STORE(c, cv);
    return (int)((in[0] & 1) | (in[1] & 2) | (in[2] & 4) | (in[3] & 8));
}

/* node_rates for the four nodes i..i+3, pressure p[0..3], with the cross-shear not relative */
static void HW_VEC(rates_block)(const double *basis, int n, int i, const double y[27], const double *p,
                                int weighting, double friction, double h, double *integrals) {
    const double *b = basis + i;   /* row k: b + k n */
    hw_vd pv = HW_LOAD(p), bk = HW_LOAD(b + 3 * (size_t)n);
    hw_vd v1 = bk * y[3 * 3 + 1], v2 = bk * y[3 * 3 + 2];
    _Pragma("GCC unroll 5") for (int k = 4; k < 9; k++) {
        bk = HW_LOAD(b + (size_t)k * n);
        v1 += bk * y[k * 3 + 1];
        v2 += bk * y[k * 3 + 2];
    }
    hw_vd zero = {0.0, 0.0, 0.0, 0.0}, one = {1.0, 1.0, 1.0, 1.0};
    hw_vd sq = v1 * v1 + v2 * v2, speed;
    HW_VSQRT(speed, sq);   /* correctly rounded, as sqrt */
    hw_vl contact = pv > 0.0, moving = speed > 0.0;
    hw_vd w = weighting == HW_WEIGHT_SIMPLIFIED ? HW_SEL(contact, one, zero)
              : weighting == HW_WEIGHT_PRESSURE ? pv : friction * pv;
    hw_vd inv = HW_SEL(moving, w / speed, zero);
    double *ig = integrals + i;   /* integral k: ig + k n */
    size_t m = (size_t)n;
    hw_vd iv1 = inv * v1;
    HW_STORE(ig, HW_LOAD(ig) + h * (pv * speed));
    HW_STORE(ig + m, HW_LOAD(ig + m) + HW_SEL(contact, h * speed, zero));   /* + 0 out of contact: unchanged */
    HW_STORE(ig + 2 * m, HW_LOAD(ig + 2 * m) + h * pv);
    HW_STORE(ig + 3 * m, HW_LOAD(ig + 3 * m) + h * (iv1 * v1));
    HW_STORE(ig + 4 * m, HW_LOAD(ig + 4 * m) + h * (iv1 * v2));
    HW_STORE(ig + 5 * m, HW_LOAD(ig + 5 * m) + h * (inv * v2 * v2));
}
