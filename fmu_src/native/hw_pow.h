/* The vector pow's block (kernels.c's hw_pow_shape_path), included by kernels.c once for every instruction set
 * it is compiled for: HW_POW_BLOCK_FN names the function. The arithmetic is the same in each (IEEE
 * double, no fused multiply-add), so every copy gives the same bits. */
/* out[0..16) = b^e for the block b[0..16); flag[t] nonzero where lane t lies outside the range; returns
 * nonzero where any does */
static int HW_POW_BLOCK_FN(const double *in, double e, double *out, long long *flag) {
    enum { U = HW_POW_BLOCK / 4 };
    hw_vd b[U], k[U], m[U], s[U], z[U], r[U], y[U], n[U], x[U], q[U];
    hw_vl bad = {0, 0, 0, 0};
    HW_EACH memcpy(&b[u], in + 4 * u, sizeof b[u]);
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
        memcpy(out + 4 * u, &res, sizeof res);
        hw_vl lane = ~((b[u] >= 0x1p-1000) & (b[u] <= 1.0) & (y[u] >= -HW_POW_RANGE) & (y[u] <= HW_POW_RANGE));
        memcpy(flag + 4 * u, &lane, sizeof lane);
        bad |= lane;
    }
    return (bad[0] | bad[1] | bad[2] | bad[3]) != 0;
}
