/*
 * hipwear's FMI 2.0 co-simulation runtime: the binary of HipWear.fmu and GaitDriver.fmu.
 *
 * It embeds CPython and calls the FMU's Python slave through one small Python adapter
 * (hipwear.fmi.boundary, bundled in the FMU's resources). It replaces pythonfmu's C++ export
 * library, whose interpreter teardown (Py_Finalize on a worker thread while the host runs its exit
 * handlers) crashed hosts at exit and whose errors were all fmi2Fatal. pythonfmu still writes the
 * modelDescription and packages the FMU.
 *
 * Design:
 *   - Python is found by itself. If the host process already runs an initialised interpreter
 *     (fmpy, libcosimpy, ...), that one is used. Otherwise the runtime loads the Python library
 *     recorded at build time (resources/hipwear_python.txt: library, home, path lines; the
 *     variables HIPWEAR_PYTHON_LIBRARY, HIPWEAR_PYTHON_HOME and HIPWEAR_PYTHON_PATH override them)
 *     with RTLD_GLOBAL, so that extension modules such as numpy's resolve against it, initialises
 *     it without signal handlers, adds the recorded site-packages, and releases the GIL.
 *   - The interpreter is never finalised: not at fmi2FreeInstance, not at library unload, not at
 *     process exit. Nothing of Python's teardown can race the host's exit.
 *   - Every call is checked before it reaches Python: an unknown instance or state pointer
 *     (a second fmi2FreeInstance, a NULL state) is refused with fmi2Error, never dereferenced.
 *   - Python decides the FMI status: the adapter answers every call with (status, payload, log
 *     messages) and never raises; a Python exception that escapes anyway is reported as fmi2Error
 *     with its text. fmi2Fatal is returned only when Python itself cannot be had.
 *   - All Python C-API functions are looked up with dlsym (no link-time dependency on libpython,
 *     no Python headers needed to compile): only long-stable functions of the C API are used.
 *
 * Compile: cc -shared -fPIC -O2 -fvisibility=hidden -o ID.so hipwear_fmi2.c -ldl -lpthread
 *          -DHW_GUID='"{...}"' -DHW_ENTRY='"core_package.fmi.boundary"' -DHW_SLAVE='"slave_module"'
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <wchar.h>

#ifndef HW_GUID
#error "HW_GUID must be defined"
#endif
#ifndef HW_ENTRY
#error "HW_ENTRY (the adapter module) must be defined"
#endif
#ifndef HW_SLAVE
#error "HW_SLAVE (the slave module) must be defined"
#endif

/* ------------------------------------------------------------------ FMI 2.0 types (fmi2TypesPlatform.h,
 * fmi2FunctionTypes.h of the standard) */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))

/* ------------------------------------------------------------------ the Python C API, by dlsym */
typedef struct _object PyObject;
typedef ssize_t Py_ssize_t;
typedef int PyGILState_STATE;
typedef void PyThreadState;

static struct {
    int (*IsInitialized)(void);
    void (*InitializeEx)(int);
    void (*SetPythonHome)(const wchar_t *);
    wchar_t *(*DecodeLocale)(const char *, size_t *);
    PyThreadState *(*EvalSaveThread)(void);
    PyGILState_STATE (*GILEnsure)(void);
    void (*GILRelease)(PyGILState_STATE);
    PyObject *(*ImportModule)(const char *);
    PyObject *(*GetAttrString)(PyObject *, const char *);
    PyObject *(*CallMethodObjArgs)(PyObject *, PyObject *, ...);
    PyObject *(*CallFunctionObjArgs)(PyObject *, ...);
    PyObject *(*UnicodeFromString)(const char *);
    PyObject *(*UnicodeDecodeFSDefault)(const char *);
    PyObject *(*UnicodeInternFromString)(const char *);
    const char *(*UnicodeAsUTF8)(PyObject *);
    PyObject *(*BytesFromStringAndSize)(const char *, Py_ssize_t);
    int (*BytesAsStringAndSize)(PyObject *, char **, Py_ssize_t *);
    PyObject *(*LongFromLong)(long);
    long (*LongAsLong)(PyObject *);
    PyObject *(*FloatFromDouble)(double);
    PyObject *(*TupleNew)(Py_ssize_t);
    int (*TupleSetItem)(PyObject *, Py_ssize_t, PyObject *);
    PyObject *(*TupleGetItem)(PyObject *, Py_ssize_t);
    Py_ssize_t (*TupleSize)(PyObject *);
    PyObject *(*ErrOccurred)(void);
    void (*ErrFetch)(PyObject **, PyObject **, PyObject **);
    void (*ErrClear)(void);
    PyObject *(*ObjectStr)(PyObject *);
    void (*DecRef)(PyObject *);
    void (*IncRef)(PyObject *);
    PyObject *None;
} py;

static pthread_mutex_t py_lock = PTHREAD_MUTEX_INITIALIZER;
static int py_ready = 0;          /* 1: the API is bound and an interpreter runs */
static char py_failure[2048] = ""; /* why Python could not be had (reported to every instantiation) */

static void *sym(void *lib, const char *name, int *missing) {
    void *p = dlsym(lib, name);
    if (!p) {
        if (!*missing)
            snprintf(py_failure, sizeof py_failure,
                     "HipWear runtime: the Python library lacks the C-API function %s (a CPython 3.8 or newer is needed)",
                     name);
        *missing = 1;
    }
    return p;
}

static int bind_api(void *lib) {
    int missing = 0;
#define BIND(field, name) *(void **)(&py.field) = sym(lib, name, &missing)
    BIND(IsInitialized, "Py_IsInitialized");
    BIND(InitializeEx, "Py_InitializeEx");
    BIND(SetPythonHome, "Py_SetPythonHome");
    BIND(DecodeLocale, "Py_DecodeLocale");
    BIND(EvalSaveThread, "PyEval_SaveThread");
    BIND(GILEnsure, "PyGILState_Ensure");
    BIND(GILRelease, "PyGILState_Release");
    BIND(ImportModule, "PyImport_ImportModule");
    BIND(GetAttrString, "PyObject_GetAttrString");
    BIND(CallMethodObjArgs, "PyObject_CallMethodObjArgs");
    BIND(CallFunctionObjArgs, "PyObject_CallFunctionObjArgs");
    BIND(UnicodeFromString, "PyUnicode_FromString");
    BIND(UnicodeDecodeFSDefault, "PyUnicode_DecodeFSDefault");
    BIND(UnicodeInternFromString, "PyUnicode_InternFromString");
    BIND(UnicodeAsUTF8, "PyUnicode_AsUTF8");
    BIND(BytesFromStringAndSize, "PyBytes_FromStringAndSize");
    BIND(BytesAsStringAndSize, "PyBytes_AsStringAndSize");
    BIND(LongFromLong, "PyLong_FromLong");
    BIND(LongAsLong, "PyLong_AsLong");
    BIND(FloatFromDouble, "PyFloat_FromDouble");
    BIND(TupleNew, "PyTuple_New");
    BIND(TupleSetItem, "PyTuple_SetItem");
    BIND(TupleGetItem, "PyTuple_GetItem");
    BIND(TupleSize, "PyTuple_Size");
    BIND(ErrOccurred, "PyErr_Occurred");
    BIND(ErrFetch, "PyErr_Fetch");
    BIND(ErrClear, "PyErr_Clear");
    BIND(ObjectStr, "PyObject_Str");
    BIND(DecRef, "Py_DecRef");
    BIND(IncRef, "Py_IncRef");
    BIND(None, "_Py_NoneStruct");
#undef BIND
    return !missing;
}

/* PyTuple_Check is a macro; PyTuple_Size refuses (and sets an error on) what is not a tuple */
static int is_tuple(PyObject *o) {
    if (!o) return 0;
    if (py.TupleSize(o) < 0) {
        py.ErrClear();
        return 0;
    }
    return 1;
}

/* the configuration recorded by the build: resources/hipwear_python.txt, "key=value" lines */
typedef struct {
    char library[4096];
    char home[4096];
    char path[8192]; /* ':'-separated site directories */
} PyEnv;

static void trim(char *s) {
    size_t n = strlen(s);
    while (n && (s[n - 1] == '\n' || s[n - 1] == '\r' || s[n - 1] == ' ')) s[--n] = '\0';
}

static void read_env(const char *resources, PyEnv *env) {
    memset(env, 0, sizeof *env);
    char file[4200];
    snprintf(file, sizeof file, "%s/hipwear_python.txt", resources);
    FILE *fh = fopen(file, "r");
    if (fh) {
        char line[8192];
        while (fgets(line, sizeof line, fh)) {
            trim(line);
            if (strncmp(line, "library=", 8) == 0) snprintf(env->library, sizeof env->library, "%s", line + 8);
            else if (strncmp(line, "home=", 5) == 0) snprintf(env->home, sizeof env->home, "%s", line + 5);
            else if (strncmp(line, "path=", 5) == 0) {
                size_t n = strlen(env->path);
                snprintf(env->path + n, sizeof env->path - n, "%s%s", n ? ":" : "", line + 5);
            }
        }
        fclose(fh);
    }
    const char *v;
    if ((v = getenv("HIPWEAR_PYTHON_LIBRARY")) && *v) snprintf(env->library, sizeof env->library, "%s", v);
    if ((v = getenv("HIPWEAR_PYTHON_HOME")) && *v) snprintf(env->home, sizeof env->home, "%s", v);
    if ((v = getenv("HIPWEAR_PYTHON_PATH")) && *v) snprintf(env->path, sizeof env->path, "%s", v);
}

static int is_dir(const char *p) {
    struct stat st;
    return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

/* Make sure an interpreter runs; returns 1 or sets py_failure. Called with py_lock held. */
static int ensure_python(const char *resources) {
    if (py_ready) return 1;
    py_failure[0] = '\0';
    /* 1. a host that already runs Python (fmpy, libcosimpy, ...): use its interpreter */
    int (*host_initialized)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    PyEnv env;
    read_env(resources, &env);
    int own = 0;
    if (host_initialized && host_initialized()) {
        if (!bind_api(RTLD_DEFAULT)) return 0;
    } else {
        /* 2. load the recorded Python library, globally, so that numpy's extension modules see it */
        void *lib = host_initialized ? RTLD_DEFAULT : NULL;
        if (!lib) {
            if (!env.library[0]) {
                snprintf(py_failure, sizeof py_failure,
                         "HipWear runtime: no Python library is recorded in %s/hipwear_python.txt and "
                         "HIPWEAR_PYTHON_LIBRARY is not set", resources);
                return 0;
            }
            lib = dlopen(env.library, RTLD_NOW | RTLD_GLOBAL);
            if (!lib) {
                snprintf(py_failure, sizeof py_failure,
                         "HipWear runtime: cannot load the Python library %s (recorded at build time; install "
                         "that Python or set HIPWEAR_PYTHON_LIBRARY to a libpython3.x.so): %s",
                         env.library, dlerror());
                return 0;
            }
        }
        if (!bind_api(lib)) return 0;
        if (env.home[0]) {
            if (!is_dir(env.home)) {
                snprintf(py_failure, sizeof py_failure,
                         "HipWear runtime: the Python home %s does not exist (recorded at build time; set "
                         "HIPWEAR_PYTHON_HOME to the prefix of the Python whose library is %s)",
                         env.home, env.library);
                return 0;
            }
            wchar_t *home = py.DecodeLocale(env.home, NULL);
            if (home) py.SetPythonHome(home); /* kept for the interpreter's life, as the API requires */
        }
        py.InitializeEx(0); /* 0: the host keeps its signal handlers */
        own = 1;
    }
    PyGILState_STATE g = py.GILEnsure();
    int ok = 1;
    if (own && env.path[0]) {
        /* the build environment's site-packages (numpy, scipy), with their .pth files */
        PyObject *site = py.ImportModule("site");
        PyObject *add = site ? py.GetAttrString(site, "addsitedir") : NULL;
        char *paths = strdup(env.path);
        for (char *save = NULL, *p = strtok_r(paths, ":", &save); p && add; p = strtok_r(NULL, ":", &save)) {
            PyObject *arg = py.UnicodeDecodeFSDefault(p);
            PyObject *r = arg ? py.CallFunctionObjArgs(add, arg, NULL) : NULL;
            if (!r) {
                snprintf(py_failure, sizeof py_failure, "HipWear runtime: cannot add %s to Python's path", p);
                ok = 0;
                py.ErrClear();
            } else {
                py.DecRef(r);
            }
            if (arg) py.DecRef(arg);
        }
        free(paths);
        if (add) py.DecRef(add);
        if (site) py.DecRef(site);
        if (!site) {
            snprintf(py_failure, sizeof py_failure, "HipWear runtime: the embedded Python cannot import 'site'");
            py.ErrClear();
            ok = 0;
        }
    }
    py.GILRelease(g);
    if (own) py.EvalSaveThread(); /* release the GIL for good; the interpreter is never finalised */
    py_ready = ok || own;         /* an interpreter that runs stays usable, even after a path error */
    return ok;
}

/* ------------------------------------------------------------------ instances and states */
#define INSTANCE_MAGIC 0x48697057u /* "HipW" */
#define STATE_MAGIC 0x53746174u    /* "Stat" */

typedef struct State {
    unsigned magic;
    struct State *next;
    long id;        /* the adapter's handle */
    PyObject *blob; /* serialized bytes, cached between fmi2SerializedFMUstateSize and fmi2SerializeFMUstate */
} State;

typedef struct Instance {
    unsigned magic;
    struct Instance *next;
    PyObject *adapter;
    PyObject *strings; /* the last fmi2GetString result, kept alive until the next call */
    fmi2CallbackFunctions cb;
    char name[256];
    int logging_on;
    State *states;
} Instance;

static pthread_mutex_t registry_lock = PTHREAD_MUTEX_INITIALIZER;
static Instance *instances = NULL;

static Instance *find(fmi2Component c) {
    Instance *found = NULL;
    pthread_mutex_lock(&registry_lock);
    for (Instance *i = instances; i; i = i->next)
        if ((void *)i == c) { found = i; break; }
    pthread_mutex_unlock(&registry_lock);
    return found;
}

/* a new state of `inst` with the adapter's handle `id` (or NULL when out of memory) */
static State *add_state(Instance *inst, long id) {
    State *s = (State *)calloc(1, sizeof(State));
    if (!s) return NULL;
    s->magic = STATE_MAGIC;
    s->id = id;
    s->next = inst->states;
    inst->states = s;
    return s;
}

static State *find_state(Instance *inst, fmi2FMUstate s) {
    for (State *st = inst->states; st; st = st->next)
        if ((void *)st == s) return st;
    return NULL;
}

/* Forward one message to the master's logger. The message is passed as the format string with
 * every '%' doubled, so that masters that format (most) and masters that print it as is both show it. */
static void emit(const fmi2CallbackFunctions *cb, const char *name, int status, const char *category,
                 const char *msg, int logging_on) {
    if (!cb || !cb->logger) return;
    if (!(logging_on || status >= fmi2Warning)) return;
    size_t n = strlen(msg), extra = 0;
    for (size_t k = 0; k < n; k++) extra += msg[k] == '%';
    char *buf = (char *)malloc(n + extra + 1);
    if (!buf) return;
    size_t j = 0;
    for (size_t k = 0; k < n; k++) {
        buf[j++] = msg[k];
        if (msg[k] == '%') buf[j++] = '%';
    }
    buf[j] = '\0';
    cb->logger(cb->componentEnvironment, name, (fmi2Status)status, category ? category : "logAll", buf);
    free(buf);
}

static void emit_error(Instance *inst, const char *msg) {
    if (inst) emit(&inst->cb, inst->name, fmi2Error, "logStatusError", msg, 1);
}

/* The text of the pending Python exception (cleared); GIL held. */
static void exception_text(char *out, size_t size) {
    PyObject *t = NULL, *v = NULL, *tb = NULL;
    py.ErrFetch(&t, &v, &tb);
    PyObject *s = v ? py.ObjectStr(v) : (t ? py.ObjectStr(t) : NULL);
    const char *txt = s ? py.UnicodeAsUTF8(s) : NULL;
    snprintf(out, size, "%s", txt ? txt : "unknown Python error");
    if (!txt) py.ErrClear();
    if (s) py.DecRef(s);
    if (t) py.DecRef(t);
    if (v) py.DecRef(v);
    if (tb) py.DecRef(tb);
}

/* Read the adapter's answer (status, payload, logs): forward the logs, return the status and a
 * new reference to the payload in *payload (if asked). Steals `result`. GIL held. */
static fmi2Status answer(Instance *inst, const char *what, PyObject *result, PyObject **payload) {
    if (payload) *payload = NULL;
    if (!result) {
        char text[2048], msg[2300];
        exception_text(text, sizeof text);
        snprintf(msg, sizeof msg, "HipWear runtime: %s failed: %s", what, text);
        emit_error(inst, msg);
        return fmi2Error;
    }
    if (!is_tuple(result) || py.TupleSize(result) != 3) {
        py.DecRef(result);
        char msg[256];
        snprintf(msg, sizeof msg, "HipWear runtime: %s: the adapter answered with something else than "
                                  "(status, payload, logs)", what);
        emit_error(inst, msg);
        return fmi2Error;
    }
    long status = py.LongAsLong(py.TupleGetItem(result, 0));
    if (status < 0 || status > 4) status = fmi2Error;
    PyObject *logs = py.TupleGetItem(result, 2);
    if (logs != py.None && is_tuple(logs)) {
        Py_ssize_t n = py.TupleSize(logs);
        for (Py_ssize_t k = 0; k < n; k++) {
            PyObject *rec = py.TupleGetItem(logs, k);
            if (!rec || !is_tuple(rec) || py.TupleSize(rec) != 3) continue;
            long st = py.LongAsLong(py.TupleGetItem(rec, 0));
            const char *cat = py.UnicodeAsUTF8(py.TupleGetItem(rec, 1));
            const char *msg = py.UnicodeAsUTF8(py.TupleGetItem(rec, 2));
            if (py.ErrOccurred()) { py.ErrClear(); continue; }
            emit(&inst->cb, inst->name, (int)st, cat, msg ? msg : "", inst->logging_on);
        }
    }
    if (payload) {
        *payload = py.TupleGetItem(result, 1);
        py.IncRef(*payload);
    }
    py.DecRef(result);
    return (fmi2Status)status;
}

/* call adapter.<method>(args...) with new references in args (consumed), answer() its result */
static fmi2Status call(Instance *inst, const char *method, PyObject **payload, int nargs, ...) {
    PyObject *args[8] = {NULL};
    va_list ap;
    va_start(ap, nargs);
    for (int k = 0; k < nargs && k < 8; k++) args[k] = va_arg(ap, PyObject *);
    va_end(ap);
    PyObject *name = py.UnicodeFromString(method);
    PyObject *result = NULL;
    int ok = name != NULL;
    for (int k = 0; k < nargs; k++) ok = ok && args[k] != NULL;
    if (ok) result = py.CallMethodObjArgs(inst->adapter, name, args[0], args[1], args[2], args[3], args[4], args[5],
                                          args[6], args[7], NULL);
    for (int k = 0; k < nargs; k++) if (args[k]) py.DecRef(args[k]);
    if (name) py.DecRef(name);
    if (!ok && !py.ErrOccurred()) {
        emit_error(inst, "HipWear runtime: out of memory building a Python call");
        return fmi2Error;
    }
    return answer(inst, method, result, payload);
}

#define GIL_BEGIN PyGILState_STATE gil__ = py.GILEnsure();
#define GIL_END py.GILRelease(gil__);

/* not an instance of this FMU (freed, NULL or foreign): fmi2Error, and no logger to tell */
#define CHECK_INSTANCE(c)     \
    Instance *inst = find(c); \
    if (!inst) return fmi2Error;

static PyObject *vr_bytes(const fmi2ValueReference vr[], size_t n) {
    return py.BytesFromStringAndSize((const char *)vr, (Py_ssize_t)(n * sizeof(fmi2ValueReference)));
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
        snprintf(msg, sizeof msg, "HipWear: cannot start the FMU's Python code (%s from %s): %s", HW_ENTRY, res,
                 text);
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
