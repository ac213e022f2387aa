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

/* hw_patch_nodes' list of the nodes [a, a + 4 m): those with cos psi > cos_max about u and, for the power
 * law, a base above 0 (kernels.c's add_node, lane by lane), placed from k on with the base of their
 * pressure's shape; returns the place after the last. Place k <= the node's own index is written for
 * every node of a block that holds one (without a branch), so a part writes only its own places. */
static int HW_VEC(scan_range)(const double *basis, int n, int a, int m, const double u[3], int shape, double cos_max,
                              double s2max, int *index, double *base_out, int k) {
    const double *r0 = basis, *r1 = basis + n, *r2 = basis + 2 * (size_t)n;
    double base[4];
    for (int i = a; i < a + 4 * m; i += 4) {
        hw_vd cv = HW_LOAD(r0 + i) * u[0] + HW_LOAD(r1 + i) * u[1] + HW_LOAD(r2 + i) * u[2];   /* nn . u */
        hw_vl in = cv > cos_max;
        if (!(in[0] | in[1] | in[2] | in[3])) continue;   /* most blocks hold none */
        hw_vd bv;
        if (shape == HW_SHAPE_POWER) {
            bv = 1.0 - (1.0 - cv * cv) / s2max;
            in &= bv > 0.0;
        } else {
            bv = cv - cos_max;
        }
        HW_STORE(base, bv);
        for (int t = 0; t < 4; t++) {
            index[k] = i + t;
            base_out[k] = base[t];
            k += (int)(in[t] & 1);
        }
    }
    return k;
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

/* the rates of the listed nodes at places [a, b) of index (pressure p), the cross-shear not relative:
 * four at a time where the list rises by one (four neighbouring nodes), node_rates elsewhere */
static void HW_VEC(rates_range)(const double *basis, int n, const int *index, const double *p, int a, int b,
                                const double y[27], int weighting, double friction, double h, double *integrals) {
    for (int j = a; j < b;) {
        int i = index[j];
        if (j + 4 <= b && index[j + 3] == i + 3) {   /* the list rises: i..i+3 */
            HW_VEC(rates_block)(basis, n, i, y, p + j, weighting, friction, h, integrals);
            j += 4;
            continue;
        }
        node_rates(basis, y, p[j], weighting, 0, friction, h, i, n, integrals);
        j++;
    }
}
