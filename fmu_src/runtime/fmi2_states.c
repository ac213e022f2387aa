/* FMU states of the Python-runtime FMU (runtime.h): get, set, free, serialize and deserialize, as data
 * the adapter checks; and the FMI functions it does not provide. */
#include "runtime.h"

/* ------------------------------------------------------------------ FMU states */
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    CHECK_INSTANCE(c)
    if (!state) { emit_error(inst, "HipWear: fmi2GetFMUstate called with a NULL pointer"); return fmi2Error; }
    State *existing = *state ? find_state(inst, *state) : NULL;
    if (*state && !existing) {
        emit_error(inst, "HipWear: fmi2GetFMUstate was given a state pointer that is not one of this instance's "
                         "states (set it to NULL to get a new state)");
        return fmi2Error;
    }
    fmi2Status st;
    GIL_BEGIN
    PyObject *payload = NULL;
    st = call(inst, "get_state", &payload, 1, py.LongFromLong(existing ? existing->id : -1));
    if (st < fmi2Error) {
        long id = payload ? py.LongAsLong(payload) : -1;
        if (py.ErrOccurred()) { py.ErrClear(); id = -1; }
        if (id < 0) {
            emit_error(inst, "HipWear runtime: the adapter returned no state");
            st = fmi2Error;
        } else if (existing) {
            existing->id = id;
            if (existing->blob) { py.DecRef(existing->blob); existing->blob = NULL; }
        } else {
            State *s = add_state(inst, id);
            if (!s) st = fmi2Error;
            else *state = s;
        }
    }
    if (payload) py.DecRef(payload);
    GIL_END
    return st;
}

static State *checked_state(Instance *inst, fmi2FMUstate s, const char *fname) {
    State *st = s ? find_state(inst, s) : NULL;
    if (!st) {
        char msg[300];
        snprintf(msg, sizeof msg, "HipWear: %s was given %s, not a state of this instance", fname,
                 s ? "an unknown state pointer" : "a NULL state");
        emit_error(inst, msg);
    }
    return st;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    CHECK_INSTANCE(c)
    State *s = checked_state(inst, state, "fmi2SetFMUstate");
    if (!s) return fmi2Error;
    fmi2Status st;
    GIL_BEGIN
    st = call(inst, "set_state", NULL, 1, py.LongFromLong(s->id));
    GIL_END
    return st;
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    CHECK_INSTANCE(c)
    if (!state || !*state) return fmi2OK; /* FMI 2.0: freeing a NULL state does nothing */
    State **pp = &inst->states, *s = NULL;
    for (; *pp; pp = &(*pp)->next)
        if ((void *)*pp == *state) { s = *pp; *pp = s->next; break; }
    if (!s) {
        emit_error(inst, "HipWear: fmi2FreeFMUstate was given a state pointer that is not one of this instance's");
        return fmi2Error;
    }
    fmi2Status st;
    GIL_BEGIN
    st = call(inst, "free_state", NULL, 1, py.LongFromLong(s->id));
    if (s->blob) py.DecRef(s->blob);
    GIL_END
    s->magic = 0;
    free(s);
    *state = NULL;
    return st;
}

static fmi2Status serialize(Instance *inst, State *s) {
    if (s->blob) return fmi2OK;
    PyObject *payload = NULL;
    fmi2Status st = call(inst, "serialize_state", &payload, 1, py.LongFromLong(s->id));
    if (st < fmi2Error) {
        char *buf;
        Py_ssize_t len;
        if (payload && payload != py.None && py.BytesAsStringAndSize(payload, &buf, &len) == 0) {
            s->blob = payload;
            payload = NULL;
        } else {
            if (py.ErrOccurred()) py.ErrClear();
            emit_error(inst, "HipWear runtime: the adapter returned no serialized state");
            st = fmi2Error;
        }
    }
    if (payload) py.DecRef(payload);
    return st;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    CHECK_INSTANCE(c)
    State *s = checked_state(inst, state, "fmi2SerializedFMUstateSize");
    if (!s) return fmi2Error;
    if (!size) { emit_error(inst, "HipWear: fmi2SerializedFMUstateSize called with a NULL size"); return fmi2Error; }
    fmi2Status st;
    GIL_BEGIN
    st = serialize(inst, s);
    if (st < fmi2Error) {
        char *buf;
        Py_ssize_t len;
        py.BytesAsStringAndSize(s->blob, &buf, &len);
        *size = (size_t)len;
    }
    GIL_END
    return st;
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    CHECK_INSTANCE(c)
    State *s = checked_state(inst, state, "fmi2SerializeFMUstate");
    if (!s) return fmi2Error;
    if (!bytes && size) { emit_error(inst, "HipWear: fmi2SerializeFMUstate called with a NULL buffer"); return fmi2Error; }
    fmi2Status st;
    GIL_BEGIN
    st = serialize(inst, s);
    if (st < fmi2Error) {
        char *buf;
        Py_ssize_t len;
        py.BytesAsStringAndSize(s->blob, &buf, &len);
        if ((size_t)len > size) {
            char msg[200];
            snprintf(msg, sizeof msg, "HipWear: fmi2SerializeFMUstate: the buffer holds %zu bytes, the state needs %zd "
                                      "(ask fmi2SerializedFMUstateSize)", size, len);
            emit_error(inst, msg);
            st = fmi2Error;
        } else {
            memcpy(bytes, buf, (size_t)len);
        }
        py.DecRef(s->blob); /* the next serialization sees the state as it is then */
        s->blob = NULL;
    }
    GIL_END
    return st;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    CHECK_INSTANCE(c)
    if (!state || (!bytes && size)) {
        emit_error(inst, "HipWear: fmi2DeSerializeFMUstate called with a NULL pointer");
        return fmi2Error;
    }
    fmi2Status st;
    GIL_BEGIN
    PyObject *payload = NULL;
    st = call(inst, "deserialize_state", &payload, 1, py.BytesFromStringAndSize(bytes ? bytes : "", (Py_ssize_t)size));
    if (st < fmi2Error) {
        long id = payload ? py.LongAsLong(payload) : -1;
        if (py.ErrOccurred()) { py.ErrClear(); id = -1; }
        State *s = id >= 0 ? add_state(inst, id) : NULL;
        if (!s) {
            emit_error(inst, "HipWear runtime: the adapter returned no state");
            st = fmi2Error;
        } else {
            *state = s;
        }
    }
    if (payload) py.DecRef(payload);
    GIL_END
    return st;
}

/* ------------------------------------------------------------------ what this FMU does not do */
static fmi2Status unsupported(fmi2Component c, const char *fname, fmi2Status st) {
    CHECK_INSTANCE(c)
    char msg[200];
    snprintf(msg, sizeof msg, "HipWear: %s is not supported by this FMU (see its modelDescription.xml)", fname);
    emit(&inst->cb, inst->name, st, st >= fmi2Error ? "logStatusError" : "logStatusDiscard", msg, 1);
    return st;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference a[], size_t na,
                                               const fmi2ValueReference b[], size_t nb, const fmi2Real d[],
                                               fmi2Real e[]) {
    (void)a; (void)na; (void)b; (void)nb; (void)d; (void)e;
    return unsupported(c, "fmi2GetDirectionalDerivative", fmi2Error);
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                              const fmi2Integer o[], const fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v;
    return unsupported(c, "fmi2SetRealInputDerivatives", fmi2Error);
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                               const fmi2Integer o[], fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v;
    return unsupported(c, "fmi2GetRealOutputDerivatives", fmi2Error);
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep", fmi2Error); }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetStatus", fmi2Discard);
}
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetRealStatus", fmi2Discard);
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetIntegerStatus", fmi2Discard);
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetBooleanStatus", fmi2Discard);
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)k; (void)v;
    return unsupported(c, "fmi2GetStringStatus", fmi2Discard);
}
