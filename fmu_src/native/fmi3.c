/* The FMI 3.0 co-simulation glue of the native HipWear.fmu, over the same instance as fmi2.c (life
 * cycle, checks, stepping and states are those of FMI 2.0, the messages say fmi3...), plus what FMI
 * 3.0 adds: the structural parameter `nodes` and the array outputs (the wear map of wear_law, the last
 * cycle's cross-shear and mean pressure per node, the nodes' positions and areas), declared in
 * hipwear.fmi.variables.fmi3_variables. Every bad call is fmi3Error with a log line. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_instance.h"
#include "fmi3_types.h"

#define INSTANCE3                                                   \
    hw_instance *in = checked((fmi2Component)instance);              \
    if (!in) return fmi3Error;

/* the mesh's node count: of the model, the structural parameter set, or computed from mesh_resolution and
 * cup_coverage, each checked against its declared range first (a value out of it is refused with a line,
 * never turned into a count: 1e-9 rad would be 4e17 nodes); -1 where refused */
static long long node_count(hw_instance *in, const char *fn) {
    if (in->acc_ok) return in->acc.setup.mesh.n;
    if (in->nodes_param >= 0) return in->nodes_param;
    char err[HW_MSG];
    if (check_range("mesh_resolution", in->r[VR_mesh_resolution], err) ||
        check_range("cup_coverage", in->r[VR_cup_coverage], err)) {
        logf_(in, fmi2Error, "HipWear: %s: nodes follows from mesh_resolution and cup_coverage: %s", fn, err);
        return -1;
    }
    return hw_mesh_size(in->r[VR_mesh_resolution], in->r[VR_cup_coverage]);
}

/* the values of array output `a` into out (n values) */
static void array_values(const hw_instance *in, int a, double *out, long long n) {
    if (!in->acc_ok) {   /* before initialization: zeros of the declared length */
        for (long long i = 0; i < n; i++) out[i] = 0.0;
        return;
    }
    const hw_accumulator *acc = &in->acc;
    const hw_mesh *m = &acc->setup.mesh;
    const double *f = m->frame;
    for (long long i = 0; i < n; i++) {
        const double *nn = m->normal + 3 * i;
        double v = 0.0;
        switch (a) {
        case HW3_WEAR_DEPTH_MAP: v = acc->run.wear_depth[(size_t)in->wear_law * m->n + i]; break;
        case HW3_CROSS_SHEAR_MAP: v = acc->run.has_last ? acc->run.last_cs[i] : NAN; break;
        case HW3_PRESSURE_MEAN_MAP: v = acc->run.has_last ? acc->run.last_p_mean[i] : 0.0; break;
        case HW3_NODE_X: v = m->radius * nn[0]; break;
        case HW3_NODE_Y: v = m->radius * nn[1]; break;
        case HW3_NODE_Z: v = m->radius * nn[2]; break;
        case HW3_NODE_XC: v = m->radius * (nn[0] * f[0] + nn[1] * f[3] + nn[2] * f[6]); break;
        case HW3_NODE_YC: v = m->radius * (nn[0] * f[1] + nn[1] * f[4] + nn[2] * f[7]); break;
        default: v = m->area[i]; break;
        }
        out[i] = v;
    }
}

HW_EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

HW_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n, const fmi3String cats[]) {
    INSTANCE3 in->logging_on = on;
    return fmi3OK;
}

static void log_early(fmi3LogMessageCallback log, fmi3InstanceEnvironment env, const char *msg) {
    if (log) log(env, fmi3Error, "logStatusError", msg);
}

HW_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String res, fmi3Boolean vis,
                                                    fmi3Boolean logging, fmi3InstanceEnvironment env,
                                                    fmi3LogMessageCallback log) {
    log_early(log, env, "HipWear: fmi3InstantiateModelExchange: HipWear supports only CoSimulation");
    return NULL;
}

HW_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String res,
                                                         fmi3Boolean vis, fmi3Boolean logging,
                                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                                         fmi3ClockUpdateCallback clock, void *lock, void *unlock) {
    log_early(log, env, "HipWear: fmi3InstantiateScheduledExecution: HipWear supports only CoSimulation");
    return NULL;
}

HW_EXPORT fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                                   fmi3Boolean visible, fmi3Boolean logging, fmi3Boolean event_mode,
                                                   fmi3Boolean early_return, const fmi3ValueReference required[],
                                                   size_t n_required, fmi3InstanceEnvironment env,
                                                   fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback upd) {
    if (!token || strcmp(token, HW_GUID) != 0) {
        char msg[512];
        snprintf(msg, sizeof msg, "HipWear: fmi3InstantiateCoSimulation: instantiationToken %s does not match this "
                 "FMU's %s (a modelDescription of another build?)", token ? token : "NULL", HW_GUID);
        log_early(log, env, msg);
        return NULL;
    }
    if (event_mode) {   /* the modelDescription declares hasEventMode = false */
        log_early(log, env, "HipWear: fmi3InstantiateCoSimulation: eventModeUsed = true is invalid: valid is false "
                  "(HipWear declares no Event Mode, hasEventMode = false: it runs in Step Mode only)");
        return NULL;
    }
    hw_instance *in = new_instance(name, logging, NULL);
    if (!in) {
        log_early(log, env, "HipWear: fmi3InstantiateCoSimulation: out of memory");
        return NULL;
    }
    in->log3 = (void (*)(void *, int, const char *, const char *))log;
    in->env3 = env;
    return in;
}

HW_EXPORT void fmi3FreeInstance(fmi3Instance instance) { fmi2FreeInstance((fmi2Component)instance); }

/* Configuration Mode (FMI 3.0, section 4.2.3): entered from Instantiated, left back to it; inside it only
 * the structural parameter nodes may be set (it may be set in Instantiated too) */
HW_EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    INSTANCE3
    if (in->life != INSTANTIATED || in->configuring) {
        logf_(in, fmi2Error, "HipWear: fmi3EnterConfigurationMode is allowed only in the Instantiated state (it is %s)",
              in->configuring ? "Configuration Mode" : LIFE[in->life]);
        return fmi3Error;
    }
    in->configuring = 1;
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    INSTANCE3
    if (!in->configuring) {
        logf_(in, fmi2Error, "HipWear: fmi3ExitConfigurationMode is allowed only in Configuration Mode (it is %s)",
              LIFE[in->life]);
        return fmi3Error;
    }
    in->configuring = 0;
    return fmi3OK;
}

static int not_configuring(hw_instance *in, const char *fn) {
    if (!in->configuring) return 0;
    logf_(in, fmi2Error, "HipWear: %s is not allowed in Configuration Mode (only nodes may be set there): call "
          "fmi3ExitConfigurationMode first", fn);
    return -1;
}

HW_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean tol_defined, fmi3Float64 tol,
                                                 fmi3Float64 start, fmi3Boolean stop_defined, fmi3Float64 stop) {
    INSTANCE3
    if (not_configuring(in, "fmi3EnterInitializationMode")) return fmi3Error;
    fmi2Status st = fmi2SetupExperiment((fmi2Component)instance, tol_defined, tol, start, stop_defined, stop);
    if (st != fmi2OK) return (fmi3Status)st;
    return (fmi3Status)fmi2EnterInitializationMode((fmi2Component)instance);
}

HW_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    return (fmi3Status)fmi2ExitInitializationMode((fmi2Component)instance);
}

HW_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    INSTANCE3 logf_(in, fmi2Error, "HipWear: fmi3EnterEventMode: HipWear has no events (eventModeUsed = false)");
    return fmi3Error;
}

HW_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    INSTANCE3
    logf_(in, fmi2Error, "HipWear: fmi3EnterStepMode is allowed only in Event Mode, which HipWear does not have "
          "(eventModeUsed = false): after fmi3ExitInitializationMode it is in Step Mode already (it is %s)",
          LIFE[in->life]);
    return fmi3Error;
}

HW_EXPORT fmi3Status fmi3Terminate(fmi3Instance instance) { return (fmi3Status)fmi2Terminate((fmi2Component)instance); }
HW_EXPORT fmi3Status fmi3Reset(fmi3Instance instance) { return (fmi3Status)fmi2Reset((fmi2Component)instance); }

HW_EXPORT fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior,
                                fmi3Boolean *event_needed, fmi3Boolean *terminate, fmi3Boolean *early_return,
                                fmi3Float64 *last_time) {
    fmi2Status st = fmi2DoStep((fmi2Component)instance, t, h, no_prior);
    hw_instance *in = checked((fmi2Component)instance);
    if (event_needed) *event_needed = false;
    if (terminate) *terminate = false;
    if (early_return) *early_return = false;
    if (last_time && in) *last_time = in->time;
    return (fmi3Status)st;
}

/* ---------------------------------------------------------------- values */
static int is_array(fmi3ValueReference vr) { return vr >= HW3_VR_ARRAYS && vr < HW3_VR_ARRAYS + HW3_N_ARRAYS; }

HW_EXPORT fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    fmi3Float64 values[], size_t n_values) {
    INSTANCE3
    if (check_arrays(in, vr, nvr, values, "fmi3GetFloat64")) return fmi3Error;
    long long nodes = node_count(in, "fmi3GetFloat64");
    if (nodes < 0) return fmi3Error;
    size_t need = 0;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] == HW3_VR_TIME || is_array(vr[k])) {
            need += vr[k] == HW3_VR_TIME ? 1 : (size_t)nodes;
            continue;
        }
        if (check_vr(in, vr[k], HW_REAL, "fmi3GetFloat64")) return fmi3Error;
        need += 1;
    }
    if (need != n_values) {
        logf_(in, fmi2Error, "HipWear: fmi3GetFloat64: nValues = %zu is invalid: valid is %zu (the map outputs have "
              "nodes = %lld values each)", n_values, need, nodes);
        return fmi3Error;
    }
    size_t j = 0;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] == HW3_VR_TIME) {
            values[j++] = in->time;
        } else if (is_array(vr[k])) {
            array_values(in, (int)(vr[k] - HW3_VR_ARRAYS), values + j, nodes);
            j += (size_t)nodes;
        } else {
            values[j++] = in->r[vr[k]];
        }
    }
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Float64 values[], size_t n_values) {
    INSTANCE3
    if (not_configuring(in, "fmi3SetFloat64") || check_counts(in, nvr, n_values, "fmi3SetFloat64") ||
        check_settable(in, vr, nvr, values, HW_REAL, "fmi3SetFloat64"))
        return fmi3Error;
    for (size_t k = 0; k < nvr; k++) in->r[vr[k]] = values[k];
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Int32 values[], size_t n_values) {
    INSTANCE3
    if (check_counts(in, nvr, n_values, "fmi3GetInt32") || check_gettable(in, vr, nvr, values, HW_INTEGER, "fmi3GetInt32"))
        return fmi3Error;
    for (size_t k = 0; k < nvr; k++) values[k] = in->b[vr[k]];
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Int32 values[], size_t n_values) {
    INSTANCE3
    if (not_configuring(in, "fmi3SetInt32") || check_counts(in, nvr, n_values, "fmi3SetInt32") ||
        check_settable(in, vr, nvr, values, HW_INTEGER, "fmi3SetInt32"))
        return fmi3Error;
    for (size_t k = 0; k < nvr; k++) in->b[vr[k]] = values[k];
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    fmi3Boolean values[], size_t n_values) {
    INSTANCE3
    if (check_counts(in, nvr, n_values, "fmi3GetBoolean") ||
        check_gettable(in, vr, nvr, values, HW_BOOLEAN, "fmi3GetBoolean"))
        return fmi3Error;
    for (size_t k = 0; k < nvr; k++) values[k] = in->b[vr[k]] != 0;
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Boolean values[], size_t n_values) {
    INSTANCE3
    if (not_configuring(in, "fmi3SetBoolean") || check_counts(in, nvr, n_values, "fmi3SetBoolean") ||
        check_settable(in, vr, nvr, values, HW_BOOLEAN, "fmi3SetBoolean"))
        return fmi3Error;
    for (size_t k = 0; k < nvr; k++) in->b[vr[k]] = values[k] ? 1 : 0;
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3String values[], size_t n_values) {
    INSTANCE3
    if (check_counts(in, nvr, n_values, "fmi3GetString") ||
        check_gettable(in, vr, nvr, values, HW_STRING, "fmi3GetString"))
        return fmi3Error;
    for (size_t k = 0; k < nvr; k++) values[k] = in->s[vr[k]];
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3String values[], size_t n_values) {
    INSTANCE3
    if (not_configuring(in, "fmi3SetString") || check_counts(in, nvr, n_values, "fmi3SetString")) return fmi3Error;
    return (fmi3Status)fmi2SetString((fmi2Component)instance, vr, nvr, values);
}

HW_EXPORT fmi3Status fmi3GetUInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 values[], size_t n_values) {
    INSTANCE3
    if (check_counts(in, nvr, n_values, "fmi3GetUInt64") || check_arrays(in, vr, nvr, values, "fmi3GetUInt64"))
        return fmi3Error;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] != HW3_VR_NODES) {
            logf_(in, fmi2Error, "HipWear: fmi3GetUInt64: valueReference %u is not a UInt64 variable (nodes is %d)",
                  vr[k], HW3_VR_NODES);
            return fmi3Error;
        }
        long long nodes = node_count(in, "fmi3GetUInt64");
        if (nodes < 0) return fmi3Error;
        values[k] = (fmi3UInt64)nodes;
    }
    return fmi3OK;
}

HW_EXPORT fmi3Status fmi3SetUInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 values[], size_t n_values) {
    INSTANCE3
    if (check_counts(in, nvr, n_values, "fmi3SetUInt64") || check_arrays(in, vr, nvr, values, "fmi3SetUInt64"))
        return fmi3Error;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] != HW3_VR_NODES) {
            logf_(in, fmi2Error, "HipWear: fmi3SetUInt64: valueReference %u is not a UInt64 variable (nodes is %d)",
                  vr[k], HW3_VR_NODES);
            return fmi3Error;
        }
        if (in->life != INSTANTIATED && in->life != INITIALIZATION) {
            logf_(in, fmi2Error, "HipWear: fmi3SetUInt64: nodes is a structural parameter: it can be set only before "
                  "fmi3ExitInitializationMode");
            return fmi3Error;
        }
        if (values[k] < 1 || values[k] > (fmi3UInt64)hw_mesh_size(HW_MIN_MESH_RESOLUTION, HW_MAX_COVERAGE)) {
            logf_(in, fmi2Error, "HipWear: fmi3SetUInt64: nodes = %llu is invalid: valid is the node count of the "
                  "mesh (1 to %ld)", (unsigned long long)values[k], hw_mesh_size(HW_MIN_MESH_RESOLUTION,
                                                                                HW_MAX_COVERAGE));
            return fmi3Error;
        }
        in->nodes_param = (long long)values[k];
    }
    return fmi3OK;
}

/* the types HipWear has no variable of */
#define NONE(T, CT)                                                                                          \
    HW_EXPORT fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, CT v[], \
                                    size_t n) {                                                             \
        INSTANCE3 if (!nvr) return fmi3OK;                                                                  \
        logf_(in, fmi2Error, "HipWear: fmi3Get" #T ": HipWear has no " #T " variable (valueReference %u)", vr ? vr[0] : 0); \
        return fmi3Error;                                                                                    \
    }                                                                                                        \
    HW_EXPORT fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,        \
                                    const CT v[], size_t n) {                                               \
        INSTANCE3 if (!nvr) return fmi3OK;                                                                  \
        logf_(in, fmi2Error, "HipWear: fmi3Set" #T ": HipWear has no " #T " variable (valueReference %u)", vr ? vr[0] : 0); \
        return fmi3Error;                                                                                    \
    }
NONE(Float32, fmi3Float32)
NONE(Int8, fmi3Int8)
NONE(UInt8, fmi3UInt8)
NONE(Int16, fmi3Int16)
NONE(UInt16, fmi3UInt16)
NONE(UInt32, fmi3UInt32)
NONE(Int64, fmi3Int64)
NONE(Clock, fmi3Clock)

HW_EXPORT fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t sizes[],
                                   fmi3Binary v[], size_t n) {
    INSTANCE3 if (!nvr) return fmi3OK;
    logf_(in, fmi2Error, "HipWear: fmi3GetBinary: HipWear has no Binary variable");
    return fmi3Error;
}
HW_EXPORT fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const size_t sizes[], const fmi3Binary v[], size_t n) {
    INSTANCE3 if (!nvr) return fmi3OK;
    logf_(in, fmi2Error, "HipWear: fmi3SetBinary: HipWear has no Binary variable");
    return fmi3Error;
}

/* ---------------------------------------------------------------- states (those of fmi2_states.c) */
HW_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *state) {
    return (fmi3Status)fmi2GetFMUstate((fmi2Component)instance, state);
}
HW_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state) {
    return (fmi3Status)fmi2SetFMUstate((fmi2Component)instance, state);
}
HW_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *state) {
    return (fmi3Status)fmi2FreeFMUstate((fmi2Component)instance, state);
}
HW_EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState state, size_t *size) {
    return (fmi3Status)fmi2SerializedFMUstateSize((fmi2Component)instance, state, size);
}
HW_EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState state, fmi3Byte bytes[], size_t size) {
    return (fmi3Status)fmi2SerializeFMUstate((fmi2Component)instance, state, (fmi2Byte *)bytes, size);
}
HW_EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte bytes[], size_t size,
                                             fmi3FMUState *state) {
    return (fmi3Status)fmi2DeSerializeFMUstate((fmi2Component)instance, (const fmi2Byte *)bytes, size, state);
}

/* ---------------------------------------------------------------- what HipWear does not provide */
static fmi3Status not_provided(fmi3Instance instance, const char *fn) {
    INSTANCE3 logf_(in, fmi2Error, "HipWear: %s is not provided by HipWear", fn);
    return fmi3Error;
}
HW_EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr, size_t *n) {
    return not_provided(instance, "fmi3GetNumberOfVariableDependencies");
}
HW_EXPORT fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dep, size_t ei[],
                                                 fmi3ValueReference ind[], size_t ie[], fmi3DependencyKind k[],
                                                 size_t n) {
    return not_provided(instance, "fmi3GetVariableDependencies");
}
HW_EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
                                                  const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[],
                                                  size_t ns, fmi3Float64 o[], size_t no) {
    return not_provided(instance, "fmi3GetDirectionalDerivative");
}
HW_EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference u[], size_t nu,
                                              const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[],
                                              size_t ns, fmi3Float64 o[], size_t no) {
    return not_provided(instance, "fmi3GetAdjointDerivative");
}
HW_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                              const fmi3Int32 order[], fmi3Float64 v[], size_t n) {
    return not_provided(instance, "fmi3GetOutputDerivatives");
}
HW_EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *c,
                                              fmi3Boolean *d, fmi3Boolean *e, fmi3Float64 *f) {
    return not_provided(instance, "fmi3UpdateDiscreteStates");
}
HW_EXPORT fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                            fmi3Float64 v[], fmi3IntervalQualifier q[]) {
    return not_provided(instance, "fmi3GetIntervalDecimal");
}
HW_EXPORT fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                             fmi3UInt64 c[], fmi3UInt64 r[], fmi3IntervalQualifier q[]) {
    return not_provided(instance, "fmi3GetIntervalFraction");
}
HW_EXPORT fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[]) {
    return not_provided(instance, "fmi3GetShiftDecimal");
}
HW_EXPORT fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                          fmi3UInt64 c[], fmi3UInt64 r[]) {
    return not_provided(instance, "fmi3GetShiftFraction");
}
HW_EXPORT fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                            const fmi3Float64 v[]) {
    return not_provided(instance, "fmi3SetIntervalDecimal");
}
HW_EXPORT fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                             const fmi3UInt64 c[], const fmi3UInt64 r[]) {
    return not_provided(instance, "fmi3SetIntervalFraction");
}
HW_EXPORT fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                         const fmi3Float64 v[]) {
    return not_provided(instance, "fmi3SetShiftDecimal");
}
HW_EXPORT fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t n,
                                          const fmi3UInt64 c[], const fmi3UInt64 r[]) {
    return not_provided(instance, "fmi3SetShiftFraction");
}
HW_EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return not_provided(instance, "fmi3EvaluateDiscreteStates");
}
HW_EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference vr, fmi3Float64 t) {
    return not_provided(instance, "fmi3ActivateModelPartition");
}

/* Model Exchange functions: HipWear is co-simulation only; they answer fmi3Error (some importers
 * look every function up when they load the binary) */
HW_EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    return not_provided(instance, "fmi3EnterContinuousTimeMode");
}
HW_EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean no_prior, fmi3Boolean *event,
                                                 fmi3Boolean *terminate) {
    return not_provided(instance, "fmi3CompletedIntegratorStep");
}
HW_EXPORT fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 t) { return not_provided(instance, "fmi3SetTime"); }
HW_EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t n) {
    return not_provided(instance, "fmi3SetContinuousStates");
}
HW_EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 d[], size_t n) {
    return not_provided(instance, "fmi3GetContinuousStateDerivatives");
}
HW_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 e[], size_t n) {
    return not_provided(instance, "fmi3GetEventIndicators");
}
HW_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n) {
    return not_provided(instance, "fmi3GetContinuousStates");
}
HW_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t n) {
    return not_provided(instance, "fmi3GetNominalsOfContinuousStates");
}
HW_EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) {
    return not_provided(instance, "fmi3GetNumberOfEventIndicators");
}
HW_EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) {
    return not_provided(instance, "fmi3GetNumberOfContinuousStates");
}
