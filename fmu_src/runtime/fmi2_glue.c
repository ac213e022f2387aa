/* The FMI 2.0 functions of an instance of the Python-runtime FMU (runtime.h): life cycle, values, stepping. */
#include "runtime.h"

pthread_mutex_t registry_lock = PTHREAD_MUTEX_INITIALIZER;
Instance *instances = NULL;

Instance *find(fmi2Component c) {
    Instance *found = NULL;
    pthread_mutex_lock(&registry_lock);
    for (Instance *i = instances; i; i = i->next)
        if ((void *)i == c) { found = i; break; }
    pthread_mutex_unlock(&registry_lock);
    return found;
}

/* a new state of `inst` with the adapter's handle `id` (or NULL when out of memory) */
State *add_state(Instance *inst, long id) {
    State *s = (State *)calloc(1, sizeof(State));
    if (!s) return NULL;
    s->magic = STATE_MAGIC;
    s->id = id;
    s->next = inst->states;
    inst->states = s;
    return s;
}

State *find_state(Instance *inst, fmi2FMUstate s) {
    for (State *st = inst->states; st; st = st->next)
        if ((void *)st == s) return st;
    return NULL;
}

/* ------------------------------------------------------------------ FMI functions */
EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

static void resources_path(const char *uri, char *out, size_t size) {
    /* file:///abs/path, file:/abs/path, file://localhost/abs/path, or a plain path; %XX decoded */
    const char *p = uri ? uri : "";
    if (strncmp(p, "file://localhost/", 17) == 0) p += 16;
    else if (strncmp(p, "file:///", 8) == 0) p += 7;
    else if (strncmp(p, "file:/", 6) == 0) p += 5;
    size_t j = 0;
    for (size_t k = 0; p[k] && j + 1 < size; k++) {
        if (p[k] == '%' && p[k + 1] && p[k + 2]) {
            char hex[3] = {p[k + 1], p[k + 2], 0};
            out[j++] = (char)strtol(hex, NULL, 16);
            k += 2;
        } else {
            out[j++] = p[k];
        }
    }
    while (j > 1 && out[j - 1] == '/') j--;
    out[j] = '\0';
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *callbacks, fmi2Boolean visible,
                                     fmi2Boolean loggingOn) {
    const char *iname = name ? name : "";
    char msg[4400];
    if (!callbacks) return NULL; /* FMI 2.0: callbacks are required; there is no logger to tell */
    if (type != fmi2CoSimulation) {
        emit(callbacks, iname, fmi2Error, "logStatusError",
             "HipWear: fmuType is ModelExchange, but this FMU supports only CoSimulation", 1);
        return NULL;
    }
    if (!guid || strcmp(guid, HW_GUID) != 0) {
        snprintf(msg, sizeof msg, "HipWear: fmuGUID %s does not match this FMU's guid %s (modelDescription.xml of "
                                  "another build?)", guid ? guid : "(null)", HW_GUID);
        emit(callbacks, iname, fmi2Error, "logStatusError", msg, 1);
        return NULL;
    }
    if (!resources || !*resources) {
        emit(callbacks, iname, fmi2Error, "logStatusError",
             "HipWear: fmuResourceLocation is empty; the FMU needs its resources folder", 1);
        return NULL;
    }
    char res[4096];
    resources_path(resources, res, sizeof res);
    pthread_mutex_lock(&py_lock);
    int ok = ensure_python(res);
    int ready = py_ready;
    pthread_mutex_unlock(&py_lock);
    if (!ready) {
        emit(callbacks, iname, fmi2Error, "logStatusError", py_failure, 1);
        return NULL;
    }
    if (!ok) emit(callbacks, iname, fmi2Warning, "logStatusWarning", py_failure, 1);

    Instance *inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->magic = INSTANCE_MAGIC;
    inst->cb = *callbacks;
    snprintf(inst->name, sizeof inst->name, "%s", iname);
    inst->logging_on = loggingOn;

    GIL_BEGIN
    PyObject *mod = py.ImportModule("sys");
    PyObject *path = mod ? py.GetAttrString(mod, "path") : NULL;
    PyObject *resobj = py.UnicodeDecodeFSDefault(res);
    if (path && resobj) {
        PyObject *insert = py.UnicodeFromString("insert");
        PyObject *zero = py.LongFromLong(0);
        PyObject *contains = py.GetAttrString(path, "__contains__");
        PyObject *has = contains ? py.CallFunctionObjArgs(contains, resobj, NULL) : NULL;
        int present = has && has != py.None && py.LongAsLong(has) == 1;
        if (!present) {
            PyObject *r = py.CallMethodObjArgs(path, insert, zero, resobj, NULL);
            if (r) py.DecRef(r);
        }
        if (has) py.DecRef(has);
        if (contains) py.DecRef(contains);
        py.DecRef(zero);
        py.DecRef(insert);
    }
    if (py.ErrOccurred()) py.ErrClear();
    if (path) py.DecRef(path);
    if (mod) py.DecRef(mod);
    PyObject *entry = py.ImportModule(HW_ENTRY);
    PyObject *make = entry ? py.GetAttrString(entry, "instantiate") : NULL;
    PyObject *result = NULL;
    if (make && resobj) {
        PyObject *a1 = py.UnicodeFromString(HW_SLAVE), *a2 = py.UnicodeFromString(iname);
        PyObject *a3 = py.LongFromLong(visible ? 1 : 0), *a4 = py.LongFromLong(loggingOn ? 1 : 0);
        if (a1 && a2 && a3 && a4) result = py.CallFunctionObjArgs(make, a1, a2, resobj, a3, a4, NULL);
        if (a1) py.DecRef(a1);
        if (a2) py.DecRef(a2);
        if (a3) py.DecRef(a3);
        if (a4) py.DecRef(a4);
    }
    PyObject *adapter = NULL;
    fmi2Status st;
    if (!result) {
        char text[2048];
        exception_text(text, sizeof text);
        const char *hint = strstr(text, "No module named") ? " (the Python in use lacks a package the FMU needs: set "
                           "HIPWEAR_PYTHON_PATH to the folders holding numpy and scipy, or build the FMU with the native "
                           "runtime, which needs no Python)" : "";
        snprintf(msg, sizeof msg, "HipWear: cannot start the FMU's Python code (%s from %s): %s%s", HW_ENTRY, res,
                 text, hint);
        emit(&inst->cb, inst->name, fmi2Error, "logStatusError", msg, 1);
        st = fmi2Error;
    } else {
        inst->adapter = NULL;
        st = answer(inst, "fmi2Instantiate", result, &adapter);
        if (adapter == py.None) {
            py.DecRef(adapter);
            adapter = NULL;
        }
    }
    if (resobj) py.DecRef(resobj);
    if (make) py.DecRef(make);
    if (entry) py.DecRef(entry);
    GIL_END
    if (st >= fmi2Error || !adapter) {
        free(inst);
        return NULL;
    }
    inst->adapter = adapter;
    pthread_mutex_lock(&registry_lock);
    inst->next = instances;
    instances = inst;
    pthread_mutex_unlock(&registry_lock);
    return inst;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    pthread_mutex_lock(&registry_lock);
    Instance **pp = &instances, *inst = NULL;
    for (; *pp; pp = &(*pp)->next)
        if ((void *)*pp == c) { inst = *pp; *pp = inst->next; break; }
    pthread_mutex_unlock(&registry_lock);
    if (!inst) return; /* unknown, NULL or already freed: ignored */
    GIL_BEGIN
    PyObject *ignored = NULL;
    call(inst, "free_instance", &ignored, 0);
    if (ignored) py.DecRef(ignored);
    for (State *s = inst->states, *n; s; s = n) {
        n = s->next;
        if (s->blob) py.DecRef(s->blob);
        s->magic = 0;
        free(s);
    }
    if (inst->strings) py.DecRef(inst->strings);
    py.DecRef(inst->adapter);
    GIL_END
    inst->magic = 0;
    free(inst);
}

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    CHECK_INSTANCE(c)
    (void)n;
    (void)categories;
    inst->logging_on = on; /* warnings and errors reach the logger whatever this says */
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stopDefined, fmi2Real stop) {
    CHECK_INSTANCE(c)
    fmi2Status st;
    GIL_BEGIN
    st = call(inst, "setup_experiment", NULL, 5, py.LongFromLong(tolDefined ? 1 : 0), py.FloatFromDouble(tol),
              py.FloatFromDouble(start), py.LongFromLong(stopDefined ? 1 : 0), py.FloatFromDouble(stop));
    GIL_END
    return st;
}

#define SIMPLE(fname, method)                     \
    EXPORT fmi2Status fname(fmi2Component c) {    \
        CHECK_INSTANCE(c)                 \
        fmi2Status st;                            \
        GIL_BEGIN st = call(inst, method, NULL, 0); \
        GIL_END return st;                        \
    }
SIMPLE(fmi2EnterInitializationMode, "enter_initialization_mode")
SIMPLE(fmi2ExitInitializationMode, "exit_initialization_mode")
SIMPLE(fmi2Terminate, "terminate")
SIMPLE(fmi2Reset, "reset")

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    CHECK_INSTANCE(c)
    fmi2Status st;
    GIL_BEGIN
    st = call(inst, "do_step", NULL, 3, py.FloatFromDouble(t), py.FloatFromDouble(h),
              py.LongFromLong(noSetPrior ? 1 : 0));
    GIL_END
    return st;
}

/* getters: the adapter returns the values packed (double, int32) */
static fmi2Status get_packed(fmi2Component c, const char *method, const fmi2ValueReference vr[], size_t n, void *out,
                             size_t item) {
    CHECK_INSTANCE(c)
    if (n == 0) return fmi2OK;
    if (!vr || !out) {
        char msg[200];
        snprintf(msg, sizeof msg, "HipWear: %s called with a NULL array for %zu values", method, n);
        emit_error(inst, msg);
        return fmi2Error;
    }
    fmi2Status st;
    GIL_BEGIN
    PyObject *payload = NULL;
    st = call(inst, method, &payload, 1, vr_bytes(vr, n));
    if (st < fmi2Error) {
        char *buf = NULL;
        Py_ssize_t len = 0;
        if (payload && payload != py.None && py.BytesAsStringAndSize(payload, &buf, &len) == 0 &&
            (size_t)len == n * item) {
            memcpy(out, buf, n * item);
        } else {
            if (py.ErrOccurred()) py.ErrClear();
            emit_error(inst, "HipWear runtime: the adapter returned values of the wrong size");
            st = fmi2Error;
        }
    }
    if (payload) py.DecRef(payload);
    GIL_END
    return st;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    return get_packed(c, "get_real", vr, n, v, sizeof(fmi2Real));
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    return get_packed(c, "get_integer", vr, n, v, sizeof(fmi2Integer));
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    return get_packed(c, "get_boolean", vr, n, v, sizeof(fmi2Boolean));
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    CHECK_INSTANCE(c)
    if (n == 0) return fmi2OK;
    if (!vr || !v) {
        emit_error(inst, "HipWear: fmi2GetString called with a NULL array");
        return fmi2Error;
    }
    fmi2Status st;
    GIL_BEGIN
    PyObject *payload = NULL;
    st = call(inst, "get_string", &payload, 1, vr_bytes(vr, n));
    if (st < fmi2Error) {
        if (payload && is_tuple(payload) && (size_t)py.TupleSize(payload) == n) {
            for (size_t k = 0; k < n; k++) {
                char *s = NULL;
                Py_ssize_t len = 0;
                if (py.BytesAsStringAndSize(py.TupleGetItem(payload, (Py_ssize_t)k), &s, &len) != 0) {
                    py.ErrClear();
                    s = NULL;
                }
                v[k] = s ? s : "";
            }
            if (inst->strings) py.DecRef(inst->strings);
            inst->strings = payload; /* keeps the strings alive until the next fmi2GetString */
            payload = NULL;
        } else {
            emit_error(inst, "HipWear runtime: the adapter returned strings of the wrong kind");
            st = fmi2Error;
        }
    }
    if (payload) py.DecRef(payload);
    GIL_END
    return st;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    CHECK_INSTANCE(c)
    if (n == 0) return fmi2OK;
    if (!vr || !v) { emit_error(inst, "HipWear: fmi2SetReal called with a NULL array"); return fmi2Error; }
    fmi2Status st;
    GIL_BEGIN
    st = call(inst, "set_real", NULL, 2, vr_bytes(vr, n),
              py.BytesFromStringAndSize((const char *)v, (Py_ssize_t)(n * sizeof(fmi2Real))));
    GIL_END
    return st;
}

static fmi2Status set_ints(fmi2Component c, const char *method, const fmi2ValueReference vr[], size_t n,
                           const int v[]) {
    CHECK_INSTANCE(c)
    if (n == 0) return fmi2OK;
    if (!vr || !v) { emit_error(inst, "HipWear: a set function was called with a NULL array"); return fmi2Error; }
    fmi2Status st;
    GIL_BEGIN
    st = call(inst, method, NULL, 2, vr_bytes(vr, n),
              py.BytesFromStringAndSize((const char *)v, (Py_ssize_t)(n * sizeof(int))));
    GIL_END
    return st;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    return set_ints(c, "set_integer", vr, n, v);
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    return set_ints(c, "set_boolean", vr, n, v);
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    CHECK_INSTANCE(c)
    if (n == 0) return fmi2OK;
    if (!vr || !v) { emit_error(inst, "HipWear: fmi2SetString called with a NULL array"); return fmi2Error; }
    fmi2Status st;
    GIL_BEGIN
    PyObject *tuple = py.TupleNew((Py_ssize_t)n);
    for (size_t k = 0; tuple && k < n; k++) {
        /* raw bytes (NULL as None): the adapter decodes them and names what is not UTF-8 */
        PyObject *item;
        if (v[k]) item = py.BytesFromStringAndSize(v[k], (Py_ssize_t)strlen(v[k]));
        else { item = py.None; py.IncRef(item); }
        py.TupleSetItem(tuple, (Py_ssize_t)k, item);
    }
    st = call(inst, "set_string", NULL, 2, vr_bytes(vr, n), tuple);
    GIL_END
    return st;
}

