/* The maps CSV of the FMU's result_file (hipwear.io.output's format, written whole or not at all),
 * the check that an output is a regular file or a new name, and numbers and names written as
 * Python's repr writes them (so that every message reads as the Python runtime's). */
#if !defined(_WIN32) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L   /* open, fdopen, clock_gettime */
#endif
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <fcntl.h>
#include <time.h>
#ifdef _WIN32
#include <io.h>
#include <process.h>
#include <windows.h>
#define getpid _getpid
#else
#include <unistd.h>
#endif
#ifndef O_NOFOLLOW
#define O_NOFOLLOW 0
#endif

#include "hw_model.h"

/* repr(float): the shortest digits that read back as x, fixed notation for 1e-4 <= |x| < 1e16 */
void hw_repr(double x, char *out, size_t size) {
    if (isnan(x)) { snprintf(out, size, "nan"); return; }
    if (isinf(x)) { snprintf(out, size, x > 0 ? "inf" : "-inf"); return; }
    char buf[40];
    int prec;
    for (prec = 1; prec <= 17; prec++) {
        snprintf(buf, sizeof buf, "%.*e", prec - 1, x);
        if (strtod(buf, NULL) == x) break;
    }
    /* buf: [-]d[.ddd]e[+-]XX */
    char digits[24];
    int nd = 0, neg = buf[0] == '-';
    const char *p = buf + neg;
    for (; *p && *p != 'e'; p++)
        if (*p >= '0' && *p <= '9') digits[nd++] = *p;
    digits[nd] = 0;
    int e10 = atoi(p + 1);
    while (nd > 1 && digits[nd - 1] == '0') digits[--nd] = 0;
    char res[64];
    int k = 0;
    if (neg) res[k++] = '-';
    if (e10 >= -4 && e10 < 16) {
        int point = e10 + 1;
        if (point <= 0) {
            res[k++] = '0';
            res[k++] = '.';
            for (int i = 0; i < -point; i++) res[k++] = '0';
            for (int i = 0; i < nd; i++) res[k++] = digits[i];
        } else if (point >= nd) {
            for (int i = 0; i < nd; i++) res[k++] = digits[i];
            for (int i = nd; i < point; i++) res[k++] = '0';
            res[k++] = '.';
            res[k++] = '0';
        } else {
            for (int i = 0; i < point; i++) res[k++] = digits[i];
            res[k++] = '.';
            for (int i = point; i < nd; i++) res[k++] = digits[i];
        }
        res[k] = 0;
    } else {
        res[k++] = digits[0];
        if (nd > 1) {
            res[k++] = '.';
            for (int i = 1; i < nd; i++) res[k++] = digits[i];
        }
        res[k] = 0;
        snprintf(res + k, sizeof res - k, "e%c%02d", e10 < 0 ? '-' : '+', abs(e10));
    }
    snprintf(out, size, "%s", res);
}

/* repr(str) */
void hw_repr_str(const char *s, char *out, size_t size) {
    if (!s) { snprintf(out, size, "None"); return; }
    char q = (strchr(s, '\'') && !strchr(s, '"')) ? '"' : '\'';
    size_t k = 0;
    if (size < 8) { if (size) out[0] = 0; return; }
    out[k++] = q;
    for (const unsigned char *p = (const unsigned char *)s; *p && k + 6 < size; p++) {
        unsigned char c = *p;
        if (c == '\\' || c == (unsigned char)q) { out[k++] = '\\'; out[k++] = (char)c; }
        else if (c == '\n') { out[k++] = '\\'; out[k++] = 'n'; }
        else if (c == '\r') { out[k++] = '\\'; out[k++] = 'r'; }
        else if (c == '\t') { out[k++] = '\\'; out[k++] = 't'; }
        else if (c < 0x20 || c == 0x7f) k += (size_t)snprintf(out + k, size - k, "\\x%02x", c);
        else out[k++] = (char)c;
    }
    out[k++] = q;
    out[k] = 0;
}

static const char *kind_of(const struct stat *st) {
    if (S_ISDIR(st->st_mode)) return "a folder";
#ifdef S_ISCHR
    if (S_ISCHR(st->st_mode)) return "a character device";
#endif
#ifdef S_ISBLK
    if (S_ISBLK(st->st_mode)) return "a block device";
#endif
#ifdef S_ISFIFO
    if (S_ISFIFO(st->st_mode)) return "a pipe";
#endif
#ifdef S_ISSOCK
    if (S_ISSOCK(st->st_mode)) return "a socket";
#endif
    return "not a regular file";
}

/* only a regular file or a new name in an existing folder is ever written */
int hw_check_output_path(const char *path, char *err) {
    char r[600];
    hw_repr_str(path, r, sizeof r);
    struct stat st;
    if (stat(path, &st) == 0) {
        if (!S_ISREG(st.st_mode)) {
            snprintf(err, HW_MSG, "result_file = %s is invalid: valid is a regular file or a new file name (it is %s)",
                     r, kind_of(&st));
            return -1;
        }
        return 0;
    }
    char parent[4096];
    snprintf(parent, sizeof parent, "%s", path);
    char *slash = strrchr(parent, '/');
#ifdef _WIN32
    char *bs = strrchr(parent, '\\');
    if (bs && (!slash || bs > slash)) slash = bs;
#endif
    if (!slash) return 0;   /* a name in the working folder */
    if (slash == parent) return 0;
    *slash = 0;
    if (stat(parent, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(err, HW_MSG, "result_file = %s is invalid: valid is a file in an existing folder (%s is %s)", r,
                 parent, stat(parent, &st) != 0 ? "missing" : "not a folder");
        return -1;
    }
    return 0;
}

static void json_string(FILE *fh, const char *s) {
    fputc('"', fh);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(fh, "\\%c", *p);
        else if (*p < 0x20) fprintf(fh, "\\u%04x", *p);
        else fputc(*p, fh);
    }
    fputc('"', fh);
}

static void parameters_json(FILE *fh, const hw_params *p) {
    char r[48];
    fputc('{', fh);
    for (int k = 0; k < HW_N_PARAMS; k++) {
        const hw_param_check *c = &HW_PARAM_CHECKS[k];
        const char *base = (const char *)p + c->offset;
        fprintf(fh, "%s\"%s\": ", k ? ", " : "", c->name);
        if (c->kind == HW_CHECK_RANGE) {
            hw_repr(*(const double *)base, r, sizeof r);
            fputs(r, fh);
        } else if (c->kind == HW_CHECK_BOOL) {
            fputs(*(const int *)base ? "true" : "false", fh);
        } else {
            json_string(fh, *(const char *const *)base);
        }
    }
    fputc('}', fh);
}

static void number(FILE *fh, double x) {
    if (isfinite(x)) fprintf(fh, "%.17g", x);
    else fputs("nan", fh);
}

static const char *reference_text(const char *key) {
    for (int i = 0; i < HW_N_REFERENCES; i++)
        if (strcmp(HW_REFERENCES[i].key, key) == 0) return HW_REFERENCES[i].text;
    return "";
}

/* hipwear.io.files.atomic_write in C: a new file beside `path` under a name no one can predict, created
 * exclusively (O_EXCL: an existing name, a planted link included, is never opened, never followed), so that
 * nothing but the output is ever written; renamed over `path` (a link there is replaced, not followed) */
static FILE *create_beside(const char *path, char *tmp, size_t size) {
    static unsigned long long counter = 0;
    for (int attempt = 0; attempt < 64; attempt++) {
#ifdef _WIN32
        LARGE_INTEGER q;
        QueryPerformanceCounter(&q);
        unsigned long long clock = (unsigned long long)q.QuadPart;
#else
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        unsigned long long clock = ((unsigned long long)ts.tv_nsec << 20) ^ (unsigned long long)ts.tv_sec;
#endif
        unsigned long long x = clock ^ ((unsigned long long)getpid() << 40) ^ (++counter * 0x9E3779B97F4A7C15ull) ^
                               (unsigned long long)(size_t)&counter;
        x ^= x >> 33;
        x *= 0xff51afd7ed558ccdull;
        x ^= x >> 33;
        snprintf(tmp, size, "%s.%016llx.part", path, x);
#ifdef _WIN32
        int fd = _open(tmp, _O_WRONLY | _O_CREAT | _O_EXCL | _O_BINARY, _S_IREAD | _S_IWRITE);
        if (fd >= 0) return _fdopen(fd, "wb");
#else
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW, 0666);
        if (fd >= 0) return fdopen(fd, "wb");
#endif
        if (errno != EEXIST) return NULL;
    }
    return NULL;
}

/* HipWear.write_result: accumulated wear per law; CS, mean pressure and sliding distance of the
 * last cycle; to a temporary name beside the target, renamed when complete */
int hw_write_maps(const hw_accumulator *a, const char *path, char *err) {
    const hw_setup *s = &a->setup;
    const hw_run_state *run = &a->run;
    const hw_mesh *m = &s->mesh;
    char tmp[4200], r[48];
    FILE *fh = create_beside(path, tmp, sizeof tmp);
    if (!fh) {
        snprintf(err, HW_MSG, "result_file = '%s' could not be written: %s", path, strerror(errno));
        return -1;
    }
    fprintf(fh, "# kind: hipwear wear maps written by HipWear.fmu, one row per cup node, SI units\n");
    fprintf(fh, "# cycles_completed: %lld\n", run->cycles_completed);
    hw_repr(s->cycles_per_period, r, sizeof r);
    fprintf(fh, "# cycles_per_period: %s\n", r);
    fprintf(fh, "# wear_depth: accumulated over cycles_completed x cycles_per_period cycles\n");
    fprintf(fh, "# cross_shear, pressure_mean_pa, sliding_distance_m: of the last completed cycle\n");
    fprintf(fh, "# nodes: %d\n# parameters: ", m->n);
    parameters_json(fh, &s->params);
    fputc('\n', fh);
    const char *keys[64];
    int nk = hw_references(a, keys, 64);
    for (int i = 0; i < nk; i++) fprintf(fh, "# reference_%s: %s\n", keys[i], reference_text(keys[i]));
    fprintf(fh, "x_m,y_m,z_m,xc_m,yc_m,area_m2,in_contact,cross_shear,pressure_mean_pa,sliding_distance_m");
    for (int law = 0; law < HW_N_LAWS; law++) fprintf(fh, ",wear_depth_m_%s", HW_LAW_NAMES[law]);
    fputc('\n', fh);
    const double *f = m->frame;
    for (int i = 0; i < m->n; i++) {
        const double *nn = m->normal + 3 * i;
        double row[10];
        for (int k = 0; k < 3; k++) row[k] = m->radius * nn[k];
        row[3] = m->radius * (nn[0] * f[0] + nn[1] * f[3] + nn[2] * f[6]);
        row[4] = m->radius * (nn[0] * f[1] + nn[1] * f[4] + nn[2] * f[7]);
        row[5] = m->area[i];
        row[6] = run->last_touched[i] ? 1.0 : 0.0;
        row[7] = run->last_cs[i];
        row[8] = run->last_p_mean[i];
        row[9] = 1.0 * run->last_sliding[i];
        for (int k = 0; k < 10; k++) {
            if (k) fputc(',', fh);
            number(fh, row[k]);
        }
        for (int law = 0; law < HW_N_LAWS; law++) {
            fputc(',', fh);
            number(fh, run->wear_depth[(size_t)law * m->n + i]);
        }
        fputc('\n', fh);
    }
    int bad = ferror(fh);
    if (fclose(fh) != 0) bad = 1;
    if (bad) {
        int e = errno;
        remove(tmp);
        snprintf(err, HW_MSG, "result_file = '%s' could not be written: %s", path, e ? strerror(e) : "write error");
        return -1;
    }
#ifdef _WIN32
    if (!MoveFileExA(tmp, path, MOVEFILE_REPLACE_EXISTING)) {
#else
    if (rename(tmp, path) != 0) {
#endif
        remove(tmp);
        snprintf(err, HW_MSG, "result_file = '%s' could not be written: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}
