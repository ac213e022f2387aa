/* GaitDriver.fmu's native runtime: plays an activity back as HipWear.fmu's inputs, as
 * fmu_src/gait_driver_slave.py does with hipwear.model.activity.Activity.at (linear between samples,
 * periodic; mirrored to `side`, the load scaled by `load_scale`). The activities are the shipped ones
 * and those embedded at build time (gait_generated.h, written by fmu_src/native_build.py), so the FMU
 * reads no file. Every bad call is fmi2Error with a log line, as in fmi2.c. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_types.h"
#include "gait_generated.h"

enum { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED };
static const char *const LIFE[4] = {"instantiated", "initialization mode", "step mode", "terminated"};
#define MAGIC 0x47445231u
#define STATE_MAGIC 0x47445331u
#define TAG "GDSTATE1"

typedef struct gd_state {
    unsigned magic;
    struct gd_state *next;
    unsigned char *data;
    size_t size;
} gd_state;

typedef struct gd_instance {
    unsigned magic;
    struct gd_instance *next;
    char name[256];
    fmi2CallbackFunctions cb;
    int logging_on, life, ok;
    char activity[GD_MAX_STRING + 1], side[16];
    double load_scale, time, out[6];
    int act, mirror;
    char error[1024];
    gd_state *states;
} gd_instance;

static gd_instance *instances = NULL;

static void say(gd_instance *in, fmi2Status st, const char *fmt, ...) {
    if (!in || !in->cb.logger || (st < fmi2Warning && !in->logging_on)) return;
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    in->cb.logger(in->cb.componentEnvironment, in->name, st, st >= fmi2Error ? "logStatusError" : "logAll", "%s", buf);
}

static gd_instance *checked(fmi2Component c) {
    for (gd_instance *p = instances; p; p = p->next)
        if ((void *)p == c && p->magic == MAGIC) return p;
    return NULL;
}

/* Activity.at: the inputs at time t, linear between samples, periodic (numpy.interp over one period
 * closed by the first sample), mirrored and scaled */
static void update(gd_instance *in, double t) {
    const gd_activity *a = &GD_ACTIVITIES[in->act];
    double t0 = a->time[0], p = a->period, x = fmod(t - t0, p);
    if (x < 0) x += p;
    x += t0;
    int n = a->n, j = 0;
    while (j + 1 < n && a->time[j + 1] <= x) j++;
    double ta = a->time[j], tb = j + 1 < n ? a->time[j + 1] : t0 + p;
    int k = j + 1 < n ? j + 1 : 0;
    double w = tb > ta ? (x - ta) / (tb - ta) : 0.0;
    for (int c = 0; c < 3; c++) {
        double l = a->load[3 * j + c] + w * (a->load[3 * k + c] - a->load[3 * j + c]);
        double o = a->omega[3 * j + c] + w * (a->omega[3 * k + c] - a->omega[3 * j + c]);
        if (in->mirror) {   /* the other hip: positions and forces (x, -y, z), angular velocities (-x, y, -z) */
            if (c == 1) l = -l;
            else o = -o;
        }
        in->out[c] = l * in->load_scale;
        in->out[3 + c] = o;
    }
}

static int initialize(gd_instance *in) {
    const char *base = strrchr(in->activity, '/');
    base = base ? base + 1 : in->activity;
    in->act = -1;
    for (int i = 0; i < GD_N_ACTIVITIES; i++)
        if (strcmp(GD_ACTIVITIES[i].name, in->activity) == 0 || strcmp(GD_ACTIVITIES[i].file, base) == 0) in->act = i;
    if (in->act < 0) {
        char names[1024] = "";
        for (int i = 0; i < GD_N_ACTIVITIES; i++) {
            size_t l = strlen(names);
            snprintf(names + l, sizeof names - l, "%s%s", i ? ", " : "", GD_ACTIVITIES[i].name);
        }
        snprintf(in->error, sizeof in->error, "GaitDriver initialization failed: activity = '%s' is invalid: valid is "
                 "one of %s (an activity embedded in this FMU; build it with hipwear build-fmu --kind GaitDriver "
                 "--embed-activity CSV, or --runtime python to read a CSV path)", in->activity, names);
        return -1;
    }
    if (in->side[0] && strcmp(in->side, "left") != 0 && strcmp(in->side, "right") != 0) {
        snprintf(in->error, sizeof in->error, "GaitDriver initialization failed: side = '%s' is invalid: valid is '', "
                 "'left' or 'right'", in->side);
        return -1;
    }
    if (!(isfinite(in->load_scale) && in->load_scale > 0)) {
        snprintf(in->error, sizeof in->error, "GaitDriver initialization failed: load_scale = %g is invalid: valid is "
                 "a finite number > 0", in->load_scale);
        return -1;
    }
    in->mirror = in->side[0] && strcmp(in->side, GD_ACTIVITIES[in->act].side) != 0;
    in->ok = 1;
    update(in, in->time);
    return 0;
}

HW_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
HW_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

HW_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                                        const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    gd_instance tmp;
    memset(&tmp, 0, sizeof tmp);
    if (cb) tmp.cb = *cb;
    snprintf(tmp.name, sizeof tmp.name, "%s", name ? name : "GaitDriver");
    if (type != fmi2CoSimulation) {
        say(&tmp, fmi2Error, "GaitDriver: fmi2Instantiate: GaitDriver supports only CoSimulation");
        return NULL;
    }
    if (!guid || strcmp(guid, GD_GUID) != 0) {
        say(&tmp, fmi2Error, "GaitDriver: fmi2Instantiate: fmuGUID %s does not match this FMU's %s", guid ? guid : "NULL",
            GD_GUID);
        return NULL;
    }
    gd_instance *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    *in = tmp;
    in->magic = MAGIC;
    in->logging_on = logging != 0;
    snprintf(in->activity, sizeof in->activity, "%s", GD_START_ACTIVITY);
    in->load_scale = 1.0;
    in->next = instances;
    instances = in;
    return in;
}

HW_EXPORT void fmi2FreeInstance(fmi2Component c) {
    for (gd_instance **pp = &instances; *pp; pp = &(*pp)->next)
        if ((void *)*pp == c) {
            gd_instance *in = *pp;
            *pp = in->next;
            for (gd_state *s = in->states, *n; s; s = n) {
                n = s->next;
                s->magic = 0;
                free(s->data);
                free(s);
            }
            in->magic = 0;
            free(in);
            return;
        }
}

#define INSTANCE gd_instance *in = checked(c); if (!in) return fmi2Error;

HW_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    INSTANCE in->logging_on = on != 0;
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start, fmi2Boolean sd,
                                         fmi2Real stop) {
    INSTANCE
    if (in->life != INSTANTIATED || !isfinite(start)) {
        say(in, fmi2Error, "GaitDriver: fmi2SetupExperiment: allowed once after fmi2Instantiate, with a finite startTime");
        return fmi2Error;
    }
    in->time = start;
    return fmi2OK;
}

static fmi2Status life_step(gd_instance *in, int from, int to, const char *fn) {
    if (in->life != from) {
        say(in, fmi2Error, "GaitDriver: %s is not allowed now (it is %s)", fn, LIFE[in->life]);
        return fmi2Error;
    }
    in->life = to;
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    INSTANCE return life_step(in, INSTANTIATED, INITIALIZATION, "fmi2EnterInitializationMode");
}

HW_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    INSTANCE
    if (life_step(in, INITIALIZATION, STEPPING, "fmi2ExitInitializationMode") != fmi2OK) return fmi2Error;
    if (initialize(in)) {
        say(in, fmi2Error, "%s", in->error);
        return fmi2Error;
    }
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    INSTANCE return life_step(in, STEPPING, TERMINATED, "fmi2Terminate");
}

HW_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    INSTANCE
    in->life = INSTANTIATED;
    in->ok = 0;
    in->time = 0.0;
    in->load_scale = 1.0;
    in->side[0] = 0;
    snprintf(in->activity, sizeof in->activity, "%s", GD_START_ACTIVITY);
    memset(in->out, 0, sizeof in->out);
    return fmi2OK;
}

static int check(gd_instance *in, const fmi2ValueReference vr[], size_t n, int type, int set, const char *fn) {
    if (n && !vr) return -1;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] >= GD_N_VARIABLES) {
            say(in, fmi2Error, "GaitDriver: %s: valueReference %u is not a variable of this FMU (valid: 0 to %d)", fn,
                vr[k], GD_N_VARIABLES - 1);
            return -1;
        }
        if (GD_VARIABLE_TYPES[vr[k]] != type) {
            say(in, fmi2Error, "GaitDriver: %s: valueReference %u (%s) is of another type", fn, vr[k],
                GD_VARIABLE_NAMES[vr[k]]);
            return -1;
        }
        if (set && (vr[k] >= 3 || in->life == STEPPING || in->life == TERMINATED)) {
            say(in, fmi2Error, "GaitDriver: %s: %s cannot be set %s", fn, GD_VARIABLE_NAMES[vr[k]],
                vr[k] >= 3 ? "(an output)" : "after fmi2ExitInitializationMode (a fixed parameter)");
            return -1;
        }
    }
    return 0;
}

HW_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    INSTANCE
    if (check(in, vr, n, 0, 0, "fmi2GetReal") || (n && !v)) return fmi2Error;
    for (size_t k = 0; k < n; k++) v[k] = vr[k] == GD_VR_LOAD_SCALE ? in->load_scale : in->out[vr[k] - 3];
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    INSTANCE
    if (check(in, vr, n, 0, 1, "fmi2SetReal") || (n && !v)) return fmi2Error;
    for (size_t k = 0; k < n; k++) in->load_scale = v[k];
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    INSTANCE
    if (check(in, vr, n, 3, 0, "fmi2GetString") || (n && !v)) return fmi2Error;
    for (size_t k = 0; k < n; k++) v[k] = vr[k] == GD_VR_ACTIVITY ? in->activity : in->side;
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    INSTANCE
    if (check(in, vr, n, 3, 1, "fmi2SetString") || (n && !v)) return fmi2Error;
    for (size_t k = 0; k < n; k++) {
        size_t cap = vr[k] == GD_VR_ACTIVITY ? sizeof in->activity : sizeof in->side;
        if (!v[k] || strlen(v[k]) >= cap) {
            say(in, fmi2Error, "GaitDriver: fmi2SetString: %s is NULL or longer than %zu bytes", GD_VARIABLE_NAMES[vr[k]],
                cap - 1);
            return fmi2Error;
        }
        snprintf(vr[k] == GD_VR_ACTIVITY ? in->activity : in->side, cap, "%s", v[k]);
    }
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    INSTANCE return check(in, vr, n, 1, 0, "fmi2GetInteger") || n ? fmi2Error : fmi2OK;
}
HW_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    INSTANCE return check(in, vr, n, 1, 1, "fmi2SetInteger") || n ? fmi2Error : fmi2OK;
}
HW_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    INSTANCE return check(in, vr, n, 2, 0, "fmi2GetBoolean") || n ? fmi2Error : fmi2OK;
}
HW_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    INSTANCE return check(in, vr, n, 2, 1, "fmi2SetBoolean") || n ? fmi2Error : fmi2OK;
}

HW_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    INSTANCE
    if (in->life != STEPPING || !in->ok) {
        say(in, fmi2Error, "%s", in->life != STEPPING ? "GaitDriver: fmi2DoStep is allowed only in step mode"
                                                      : (in->error[0] ? in->error : "GaitDriver is not initialized"));
        return fmi2Error;
    }
    if (!(isfinite(t) && isfinite(h) && h > 0.0)) {
        say(in, fmi2Error, "GaitDriver: fmi2DoStep: communicationStepSize = %g s is invalid: valid is a finite number > 0",
            h);
        return fmi2Error;
    }
    in->time = t + h;
    update(in, in->time);
    return fmi2OK;
}

/* states: the instance's plain values, a tag and its size checked before use */
typedef struct { char tag[8]; int life, ok, act, mirror; double load_scale, time, out[6];
                 char activity[GD_MAX_STRING + 1], side[16]; } gd_snapshot;

static void snap(const gd_instance *in, gd_snapshot *s) {
    memset(s, 0, sizeof *s);
    memcpy(s->tag, TAG, 8);
    s->life = in->life; s->ok = in->ok; s->act = in->act; s->mirror = in->mirror;
    s->load_scale = in->load_scale; s->time = in->time;
    memcpy(s->out, in->out, sizeof s->out);
    memcpy(s->activity, in->activity, sizeof s->activity);
    memcpy(s->side, in->side, sizeof s->side);
}

static int valid_snapshot(const unsigned char *data, size_t size) {
    if (size != sizeof(gd_snapshot)) return 0;
    gd_snapshot s;
    memcpy(&s, data, sizeof s);
    if (memcmp(s.tag, TAG, 8) || s.life < 0 || s.life > TERMINATED || (s.ok && (s.act < 0 || s.act >= GD_N_ACTIVITIES)) ||
        !isfinite(s.time) || !isfinite(s.load_scale) || memchr(s.activity, 0, sizeof s.activity) == NULL ||
        memchr(s.side, 0, sizeof s.side) == NULL)
        return 0;
    for (int k = 0; k < 6; k++)
        if (!isfinite(s.out[k])) return 0;
    return 1;
}

static gd_state *own(gd_instance *in, fmi2FMUstate s) {
    for (gd_state *p = in->states; p; p = p->next)
        if ((void *)p == s && p->magic == STATE_MAGIC) return p;
    return NULL;
}

static gd_state *new_state(gd_instance *in, const void *data, size_t size) {
    gd_state *s = calloc(1, sizeof *s);
    unsigned char *d = malloc(size ? size : 1);
    if (!s || !d) { free(s); free(d); return NULL; }
    memcpy(d, data, size);
    s->magic = STATE_MAGIC; s->data = d; s->size = size; s->next = in->states;
    in->states = s;
    return s;
}

HW_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    INSTANCE
    if (!state) return fmi2Error;
    gd_snapshot s;
    snap(in, &s);
    gd_state *old = *state ? own(in, *state) : NULL;
    if (old) { memcpy(old->data, &s, sizeof s); return fmi2OK; }
    gd_state *n = new_state(in, &s, sizeof s);
    if (!n) return fmi2Error;
    *state = n;
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    INSTANCE
    gd_state *s = state ? own(in, state) : NULL;
    if (!s || !valid_snapshot(s->data, s->size)) {
        say(in, fmi2Error, "GaitDriver: fmi2SetFMUstate: not a state of this instance");
        return fmi2Error;
    }
    gd_snapshot v;
    memcpy(&v, s->data, sizeof v);
    in->life = v.life; in->ok = v.ok; in->act = v.act; in->mirror = v.mirror;
    in->load_scale = v.load_scale; in->time = v.time;
    memcpy(in->out, v.out, sizeof in->out);
    memcpy(in->activity, v.activity, sizeof in->activity);
    memcpy(in->side, v.side, sizeof in->side);
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    INSTANCE
    if (!state || !*state) return fmi2OK;
    for (gd_state **pp = &in->states; *pp; pp = &(*pp)->next)
        if ((void *)*pp == *state) {
            gd_state *s = *pp;
            *pp = s->next;
            s->magic = 0;
            free(s->data);
            free(s);
            *state = NULL;
            return fmi2OK;
        }
    return fmi2Error;
}

HW_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    INSTANCE
    gd_state *s = state ? own(in, state) : NULL;
    if (!s || !size) return fmi2Error;
    *size = s->size;
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte data[], size_t size) {
    INSTANCE
    gd_state *s = state ? own(in, state) : NULL;
    if (!s || !data || size < s->size) return fmi2Error;
    memcpy(data, s->data, s->size);
    return fmi2OK;
}

HW_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte data[], size_t size, fmi2FMUstate *state) {
    INSTANCE
    if (!state || !data || !valid_snapshot((const unsigned char *)data, size)) {
        say(in, fmi2Error, "GaitDriver: fmi2DeSerializeFMUstate: the data is not a GaitDriver state (foreign states are "
                           "refused)");
        return fmi2Error;
    }
    gd_state *s = new_state(in, data, size);
    if (!s) return fmi2Error;
    *state = s;
    return fmi2OK;
}

static fmi2Status none(fmi2Component c, const char *fn) {
    INSTANCE say(in, fmi2Error, "GaitDriver: %s is not provided", fn);
    return fmi2Error;
}
HW_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                                  const fmi2ValueReference z[], size_t nz, const fmi2Real du[],
                                                  fmi2Real dz[]) { return none(c, "fmi2GetDirectionalDerivative"); }
HW_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                                 const fmi2Integer o[], const fmi2Real v[]) {
    return none(c, "fmi2SetRealInputDerivatives");
}
HW_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                                  const fmi2Integer o[], fmi2Real v[]) {
    return none(c, "fmi2GetRealOutputDerivatives");
}
HW_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return none(c, "fmi2CancelStep"); }
HW_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { return none(c, "fmi2GetStatus"); }
HW_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    return none(c, "fmi2GetRealStatus");
}
HW_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    return none(c, "fmi2GetIntegerStatus");
}
HW_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    return none(c, "fmi2GetBooleanStatus");
}
HW_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    return none(c, "fmi2GetStringStatus");
}
