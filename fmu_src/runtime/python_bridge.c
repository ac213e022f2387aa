/*
 * hipwear's FMI 2.0 co-simulation runtime for the Python runtime FMU: the binary of HipWear.fmu and GaitDriver.fmu.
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
 * Compile: cc -shared -fPIC -O2 -fvisibility=hidden -o ID.so python_bridge.c fmi2_glue.c fmi2_states.c -ldl -lpthread
 *          -DHW_GUID='"{...}"' -DHW_ENTRY='"core_package.fmi.boundary"' -DHW_SLAVE='"slave_module"'
 */
#include "runtime.h"

struct hw_python_api py;

pthread_mutex_t py_lock = PTHREAD_MUTEX_INITIALIZER;
int py_ready = 0;          /* 1: the API is bound and an interpreter runs */
char py_failure[2048] = ""; /* why Python could not be had (reported to every instantiation) */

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
int is_tuple(PyObject *o) {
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

/* The recorded (or overridden) configuration checked before Python starts: a home that holds the
 * standard library of the library's own version, and site-packages folders that exist. 1 if fine,
 * else py_failure names what is missing and the variable that overrides it. */
static int check_configuration(void *lib, const PyEnv *env) {
    const char *(*get_version)(void) = (const char *(*)(void))dlsym(lib, "Py_GetVersion");
    int major = 0, minor = 0;
    if (!get_version || sscanf(get_version(), "%d.%d", &major, &minor) != 2 || major != 3) {
        snprintf(py_failure, sizeof py_failure, "HipWear runtime: %s is not a CPython 3 library (set "
                 "HIPWEAR_PYTHON_LIBRARY to a libpython3.x.so)", env->library);
        return 0;
    }
    if (!env->home[0]) {
        snprintf(py_failure, sizeof py_failure, "HipWear runtime: no Python home is recorded (set HIPWEAR_PYTHON_HOME "
                 "to the prefix of the Python %d.%d whose library is %s)", major, minor, env->library);
        return 0;
    }
    char probe[4400];
    snprintf(probe, sizeof probe, "%s/lib/python%d.%d/encodings", env->home, major, minor);
    if (!is_dir(probe)) {
        snprintf(py_failure, sizeof py_failure, "HipWear runtime: the Python home %s has no standard library of "
                 "Python %d.%d (%s is missing; the library %s is %d.%d): set HIPWEAR_PYTHON_HOME to the prefix of that "
                 "Python, or HIPWEAR_PYTHON_LIBRARY to the library of the Python at that home", env->home, major, minor,
                 probe, env->library, major, minor);
        return 0;
    }
    char *paths = strdup(env->path);
    int ok = 1;
    for (char *save = NULL, *p = paths ? strtok_r(paths, ":", &save) : NULL; p; p = strtok_r(NULL, ":", &save)) {
        if (!is_dir(p)) {
            snprintf(py_failure, sizeof py_failure, "HipWear runtime: the site-packages folder %s (recorded at "
                     "build time, or in HIPWEAR_PYTHON_PATH) is missing (the venv that built this FMU moved or was deleted): set HIPWEAR_PYTHON_PATH to "
                     "the ':'-separated folders that hold numpy and scipy for Python %d.%d, or build the FMU with the "
                     "native runtime (hipwear build-fmu --runtime native), which needs no Python", p, major, minor);
            ok = 0;
            break;
        }
    }
    free(paths);
    return ok;
}

/* Make sure an interpreter runs; returns 1 or sets py_failure. Called with py_lock held. */
int ensure_python(const char *resources) {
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
        /* Py_InitializeEx exits the process when it cannot find the standard library: everything it
         * needs is checked first, so that a wrong configuration is an fmi2Error, never an exit */
        if (!check_configuration(lib, &env)) return 0;
        wchar_t *home = py.DecodeLocale(env.home, NULL);
        if (home) py.SetPythonHome(home); /* kept for the interpreter's life, as the API requires */
        /* isolated from the host's PYTHONPATH, PYTHONHOME and user site-packages: only the recorded
         * site-packages are searched, so no stray numpy is imported */
        int *ignore_env = (int *)dlsym(lib, "Py_IgnoreEnvironmentFlag");
        int *no_user_site = (int *)dlsym(lib, "Py_NoUserSiteDirectory");
        if (ignore_env) *ignore_env = 1;
        if (no_user_site) *no_user_site = 1;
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

/* Forward one message to the master's logger. The message is passed as the format string with
 * every '%' doubled, so that masters that format (most) and masters that print it as is both show it. */
void emit(const fmi2CallbackFunctions *cb, const char *name, int status, const char *category,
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

void emit_error(Instance *inst, const char *msg) {
    if (inst) emit(&inst->cb, inst->name, fmi2Error, "logStatusError", msg, 1);
}

/* The text of the pending Python exception (cleared); GIL held. */
void exception_text(char *out, size_t size) {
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
fmi2Status answer(Instance *inst, const char *what, PyObject *result, PyObject **payload) {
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
fmi2Status call(Instance *inst, const char *method, PyObject **payload, int nargs, ...) {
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

PyObject *vr_bytes(const fmi2ValueReference vr[], size_t n) {
    return py.BytesFromStringAndSize((const char *)vr, (Py_ssize_t)(n * sizeof(fmi2ValueReference)));
}

