/* The native FMU instance that fmi2.c (life cycle, values, stepping) and fmi2_states.c (FMU states)
 * share. */
#ifndef HW_FMI2_INSTANCE_H
#define HW_FMI2_INSTANCE_H
#include "fmi2_types.h"
#include "hw_model.h"

/* the FMI 2.0 API: exported by the FMI 2.0 binary; in the FMI 3.0 binary the same functions serve fmi3.c
 * inside it and stay hidden, so that it exports its fmi3 functions only */
#if HW_FMI_VERSION == 3
#define HW_EXPORT2
#else
#define HW_EXPORT2 HW_EXPORT
#endif

enum { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED };
extern const char *const LIFE[4];
#define INSTANCE_MAGIC 0x48575231u
#define STATE_MAGIC 0x48575331u
#define STATE_TAG "HWSTATE1"

typedef struct hw_fmu_state {
    unsigned magic;
    struct hw_fmu_state *next;
    hw_buf blob;
} hw_fmu_state;

typedef struct hw_instance {
    unsigned magic;
    struct hw_instance *next;
    char *name;
    fmi2CallbackFunctions cb;
    int logging_on, life;
    double r[HW_N_VARIABLES];
    int b[HW_N_VARIABLES];
    char *s[HW_N_VARIABLES];
    int acc_ok;
    hw_accumulator acc;
    char init_error[HW_MSG];
    int has_time;
    double time, start_time;
    int said_worn_through;
    int prev_cycle_index, said_index_ignored;   /* cycle_index at the last step; its change ignored, said */
    long long out_cycles;
    int vr_depth[HW_N_LAWS], vr_volume[HW_N_LAWS], wear_law;
    hw_fmu_state *states;
    /* FMI 3.0: its logger, and the structural parameter nodes (-1: not set, the mesh's count) */
    void (*log3)(void *env, int status, const char *category, const char *message);
    void *env3;
    long long nodes_param;
    int configuring;   /* FMI 3.0 Configuration Mode */
} hw_instance;


hw_instance *checked(fmi2Component c);
void logf_(hw_instance *in, fmi2Status st, const char *fmt, ...);
int initialize(hw_instance *in, char *err);
void free_model(hw_instance *in);
void log_notice(void *env, const char *text);
long utf8_error(const unsigned char *s, const char **why);
char *dup_string(const char *s);   /* a malloc copy, NULL when out of memory */
int vr_of(const char *name);
void set_starts(hw_instance *in);
int check_vr(hw_instance *in, fmi2ValueReference vr, int type, const char *fn);
int check_settable(hw_instance *in, const fmi2ValueReference vr[], size_t n, const void *values, int type,
                   const char *fn);
int check_counts(hw_instance *in, size_t nvr, size_t n_values, const char *fn);
int check_arrays(hw_instance *in, const fmi2ValueReference vr[], size_t n, const void *values, const char *fn);
int check_range(const char *name, double x, char *err);   /* a Real parameter against its declared range */
int check_parameters(const hw_params *p, char *err);       /* every parameter (fmi2_params.c) */
int check_gettable(hw_instance *in, const fmi2ValueReference vr[], size_t n, const void *values, int type,
                   const char *fn);
void refresh(hw_instance *in, const hw_step_state *st);
fmi2Status do_step(hw_instance *in, double t, double h);
hw_instance *new_instance(const char *name, int logging, const fmi2CallbackFunctions *cb);

#define INSTANCE(fn)                                                                              \
    hw_instance *in = checked(c);                                                                 \
    if (!in) return fmi2Error; /* not a live instance of this FMU: refused, never dereferenced */
/* the FMI 2.0 functions fmi3.c builds on (defined in fmi2.c, fmi2_values.c, fmi2_states.c) */
HW_EXPORT2 void fmi2FreeInstance(fmi2Component c);
HW_EXPORT2 fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                         fmi2Boolean stop_defined, fmi2Real stop);
HW_EXPORT2 fmi2Status fmi2EnterInitializationMode(fmi2Component c);
HW_EXPORT2 fmi2Status fmi2ExitInitializationMode(fmi2Component c);
HW_EXPORT2 fmi2Status fmi2Terminate(fmi2Component c);
HW_EXPORT2 fmi2Status fmi2Reset(fmi2Component c);
HW_EXPORT2 fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior);
HW_EXPORT2 fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]);
HW_EXPORT2 fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state);
HW_EXPORT2 fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state);
HW_EXPORT2 fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state);
HW_EXPORT2 fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size);
HW_EXPORT2 fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte data[], size_t size);
HW_EXPORT2 fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte data[], size_t size,
                                             fmi2FMUstate *state);

#endif
