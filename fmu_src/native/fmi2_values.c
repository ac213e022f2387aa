/* The FMI 2.0 get and set functions of the native HipWear.fmu, and its status and derivative
 * queries (split from fmi2.c, which holds the life cycle and stepping): every value reference,
 * type, causality and life-cycle state is checked before a value moves; a refusal is fmi2Error
 * with one log line and changes nothing. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_instance.h"

/* ---------------------------------------------------------------- values */
static const char *TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String"};
static const char *TYPE_NAMES3[] = {"Float64", "Int32", "Boolean", "String"};   /* FMI 3.0's names */

int check_vr(hw_instance *in, fmi2ValueReference vr, int type, const char *fn) {
    const char *const *names = in->log3 ? TYPE_NAMES3 : TYPE_NAMES;
    if (vr >= HW_N_VARIABLES) {
        if (in->log3 && vr >= HW3_VR_TIME && vr < HW3_VR_ARRAYS + HW3_N_ARRAYS) {   /* FMI 3.0's own variables */
            const char *what = vr == HW3_VR_TIME ? "time, the independent variable, of type Float64: use fmi3GetFloat64"
                               : vr == HW3_VR_NODES ? "nodes, of type UInt64: use fmi3GetUInt64 or fmi3SetUInt64"
                                                    : "a map output, an array of type Float64: use fmi3GetFloat64";
            logf_(in, fmi2Error, "HipWear: %s: valueReference %u is %s", fn, vr, what);
            return -1;
        }
        logf_(in, fmi2Error, "HipWear: %s: valueReference %u is not a variable of this FMU (valid: 0 to %d, see "
              "modelDescription.xml)", fn, vr, (in->log3 ? HW3_VR_ARRAYS + HW3_N_ARRAYS : HW_N_VARIABLES) - 1);
        return -1;
    }
    const hw_variable *v = &HW_VARIABLES[vr];
    if (v->type != type) {
        const char *family = in->log3 ? "fmi3" : "fmi2";
        logf_(in, fmi2Error, "HipWear: %s: valueReference %u (%s) is of type %s, not %s: use %s%s%s", fn, vr, v->name,
              names[v->type], names[type], family, strncmp(fn + 4, "Set", 3) == 0 ? "Set" : "Get", names[v->type]);
        return -1;
    }
    return 0;
}

int check_settable(hw_instance *in, const fmi2ValueReference vr[], size_t n, const void *values, int type,
                   const char *fn) {
    if (in->life == TERMINATED) {
        logf_(in, fmi2Error, "HipWear: %s after fmi2Terminate: nothing can be set (call fmi2Reset to start again)", fn);
        return -1;
    }
    if (check_arrays(in, vr, n, values, fn)) return -1;
    for (size_t k = 0; k < n; k++) {
        if (check_vr(in, vr[k], type, fn)) return -1;
        const hw_variable *v = &HW_VARIABLES[vr[k]];
        if (v->causality == HW_OUTPUT) {
            logf_(in, fmi2Error, "HipWear: %s: %s (valueReference %u) is an output and cannot be set", fn, v->name, vr[k]);
            return -1;
        }
        if (v->causality == HW_PARAMETER && in->life != INSTANTIATED && in->life != INITIALIZATION) {
            logf_(in, fmi2Error, "HipWear: %s: %s is a fixed parameter: it can be set only before "
                  "fmi2ExitInitializationMode (it is %s now)", fn, v->name, LIFE[in->life]);
            return -1;
        }
    }
    return 0;
}

int check_arrays(hw_instance *in, const fmi2ValueReference vr[], size_t n, const void *values, const char *fn) {
    if (n && (!vr || !values)) {
        logf_(in, fmi2Error, "HipWear: %s: %s = NULL with nvr = %zu: valid is an array of nvr entries", fn,
              !vr ? "vr" : "value", n);
        return -1;
    }
    return 0;
}

int check_gettable(hw_instance *in, const fmi2ValueReference vr[], size_t n, const void *values, int type,
                          const char *fn) {
    if (check_arrays(in, vr, n, values, fn)) return -1;
    for (size_t k = 0; k < n; k++)
        if (check_vr(in, vr[k], type, fn)) return -1;
    return 0;
}

/* FMI 3.0's nValues: one value per scalar variable here (the arrays are read by fmi3GetFloat64 alone) */
int check_counts(hw_instance *in, size_t nvr, size_t n_values, const char *fn) {
    if (nvr != n_values) {
        logf_(in, fmi2Error, "HipWear: %s: nValues = %zu is invalid: valid is nValueReferences = %zu (these variables "
              "are scalars)", fn, n_values, nvr);
        return -1;
    }
    return 0;
}

HW_EXPORT2 fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    INSTANCE("fmi2GetReal");
    if (check_gettable(in, vr, n, v, HW_REAL, "fmi2GetReal")) return fmi2Error;
    for (size_t k = 0; k < n; k++) v[k] = in->r[vr[k]];
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    INSTANCE("fmi2GetInteger");
    if (check_gettable(in, vr, n, v, HW_INTEGER, "fmi2GetInteger")) return fmi2Error;
    for (size_t k = 0; k < n; k++) v[k] = in->b[vr[k]];
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    INSTANCE("fmi2GetBoolean");
    if (check_gettable(in, vr, n, v, HW_BOOLEAN, "fmi2GetBoolean")) return fmi2Error;
    for (size_t k = 0; k < n; k++) v[k] = in->b[vr[k]] ? fmi2True : fmi2False;
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    INSTANCE("fmi2GetString");
    if (check_gettable(in, vr, n, v, HW_STRING, "fmi2GetString")) return fmi2Error;
    for (size_t k = 0; k < n; k++) v[k] = in->s[vr[k]];
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    INSTANCE("fmi2SetReal");
    if (check_settable(in, vr, n, v, HW_REAL, "fmi2SetReal")) return fmi2Error;
    for (size_t k = 0; k < n; k++) in->r[vr[k]] = v[k];
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    INSTANCE("fmi2SetInteger");
    if (check_settable(in, vr, n, v, HW_INTEGER, "fmi2SetInteger")) return fmi2Error;
    for (size_t k = 0; k < n; k++) in->b[vr[k]] = v[k];
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    INSTANCE("fmi2SetBoolean");
    if (check_settable(in, vr, n, v, HW_BOOLEAN, "fmi2SetBoolean")) return fmi2Error;
    for (size_t k = 0; k < n; k++) in->b[vr[k]] = v[k] != 0;
    return fmi2OK;
}

/* UTF-8 check as Python's decoder words it: 0 if valid, else the offset of the first bad byte */
long utf8_error(const unsigned char *s, const char **why) {
    for (long i = 0; s[i];) {
        unsigned char c = s[i];
        int len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
        if (!len || (c == 0xc0 || c == 0xc1 || c > 0xf4)) { *why = "invalid start byte"; return i; }
        for (int k = 1; k < len; k++)
            if ((s[i + k] >> 6) != 2) { *why = s[i + k] ? "invalid continuation byte" : "unexpected end of data"; return i; }
        i += len;
    }
    return -1;
}

static void bytes_repr(const unsigned char *s, char *out, size_t size) {   /* Python's repr(bytes) */
    size_t k = 0;
    out[k++] = 'b';
    out[k++] = '\'';
    for (; *s && k + 6 < size; s++) {
        if (*s == '\\' || *s == '\'') { out[k++] = '\\'; out[k++] = (char)*s; }
        else if (*s >= 0x20 && *s < 0x7f) out[k++] = (char)*s;
        else k += (size_t)snprintf(out + k, size - k, "\\x%02x", *s);
    }
    out[k++] = '\'';
    out[k] = 0;
}

HW_EXPORT2 fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    INSTANCE("fmi2SetString");
    if (check_settable(in, vr, n, v, HW_STRING, "fmi2SetString")) return fmi2Error;
    for (size_t k = 0; k < n; k++) {
        const char *name = HW_VARIABLES[vr[k]].name, *why = "";
        if (!v[k]) {
            logf_(in, fmi2Error, "HipWear: fmi2SetString: %s = NULL is invalid: valid is a UTF-8 string", name);
            return fmi2Error;
        }
        if (strlen(v[k]) > 65536) {
            logf_(in, fmi2Error, "HipWear: fmi2SetString: %s is %zu bytes long: valid is at most 65536", name, strlen(v[k]));
            return fmi2Error;
        }
        long bad = utf8_error((const unsigned char *)v[k], &why);
        if (bad >= 0) {
            char r[512];
            bytes_repr((const unsigned char *)v[k], r, sizeof r);
            logf_(in, fmi2Error, "HipWear: fmi2SetString: %s = %s is invalid: valid is a UTF-8 string (%s at byte %ld)",
                  name, r, why, bad);
            return fmi2Error;
        }
    }
    for (size_t k = 0; k < n; k++) {
        char *d = dup_string(v[k]);
        if (!d) return fmi2Error;
        free(in->s[vr[k]]);
        in->s[vr[k]] = d;
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------- status and derivatives (not provided) */
static fmi2Status no_status(fmi2Component c, const char *fn) {
    INSTANCE(fn);
    logf_(in, fmi2Error, "HipWear: %s: steps are synchronous; no status of this kind is provided", fn);
    return fmi2Error;
}

HW_EXPORT2 fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) {
    return no_status(c, "fmi2GetStatus");
}
HW_EXPORT2 fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    hw_instance *in = checked(c);
    if (in && s == fmi2LastSuccessfulTime && v) {
        *v = in->time;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetRealStatus");
}
HW_EXPORT2 fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) {
    return no_status(c, "fmi2GetIntegerStatus");
}
HW_EXPORT2 fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    hw_instance *in = checked(c);
    if (in && s == fmi2Terminated && v) {
        *v = fmi2False;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetBooleanStatus");
}
HW_EXPORT2 fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) {
    return no_status(c, "fmi2GetStringStatus");
}

HW_EXPORT2 fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                                 const fmi2Integer order[], const fmi2Real v[]) {
    INSTANCE("fmi2SetRealInputDerivatives");
    logf_(in, fmi2Error, "HipWear: fmi2SetRealInputDerivatives: inputs are held over a step (canInterpolateInputs = "
          "false)");
    return fmi2Error;
}
HW_EXPORT2 fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                                  const fmi2Integer order[], fmi2Real v[]) {
    INSTANCE("fmi2GetRealOutputDerivatives");
    logf_(in, fmi2Error, "HipWear: fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder = 0)");
    return fmi2Error;
}
HW_EXPORT2 fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                                  const fmi2ValueReference z[], size_t nz, const fmi2Real du[],
                                                  fmi2Real dz[]) {
    INSTANCE("fmi2GetDirectionalDerivative");
    logf_(in, fmi2Error, "HipWear: fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative = false)");
    return fmi2Error;
}
