/*
 * hipwear's wear model in C: the native runtime of HipWear.fmu (no Python on the target).
 *
 * One design in two languages: each C file mirrors a module of the Python core (hipwear/model)
 * and its functions keep the Python names, so that a reader can hold them side by side:
 *
 *   mesh.c        hipwear.model.frames, hipwear.model.mesh   (cup_pole, cup_frame, CupMesh.build)
 *   contact.c     hipwear.model.contact.*                    (fitted, elastic_foundation, hertz, worn)
 *   laws.c        hipwear.model.laws.archard, .liu           (the six built-in laws)
 *   kernels.c     hipwear.model.kernels, kinematics, cross_shear (the per-step pass, step_matrix, CS)
 *   step.c        hipwear.model.step                         (validate_step, plan_step, rim_rule, ...)
 *   cycle.c       hipwear.model.cycle, hipwear.model.longterm, hipwear.model.creep
 *   cycle_marks.c hipwear.model.cycle_marks, and step.integrate_clocked / integrate_marked
 *   accumulator.c hipwear.model.accumulator                  (WearAccumulator: init, step, probe, outputs)
 *   output.c      hipwear.io.output (the maps CSV), repr of numbers as Python writes them
 *   state.c       the FMU state as bytes, checked before anything is read from it
 *   fmi2.c        the FMI 2.0 glue (hipwear.fmi.boundary + fmu_src/hipwear_slave.py)
 *
 * hw_generated.h is written at build time from the one declaration of every variable, parameter,
 * law, reference and calibration table (hipwear.fmi.variables, hipwear.model.parameters,
 * hipwear.citations, the tables in models/contact): nothing is declared twice.
 * Units are SI throughout. Property tests hold this core equal to the Python core to 1e-12.
 */
#ifndef HW_MODEL_H
#define HW_MODEL_H

#include <stddef.h>
#include "hw_generated.h"

#define HW_MSG 1024

/* ---------------------------------------------------------------- frames and mesh (mesh.c) */
typedef struct {
    int n;               /* nodes */
    double radius;       /* cup radius r_c [m] */
    double coverage;     /* polar angle of the rim [rad] */
    double frame[9];     /* row-major 3x3: columns x_c, y_c, z_c of the cup frame */
    double *normal;      /* n x 3 */
    double *area;        /* n [m^2] */
    double *theta;       /* n, polar angle from the pole [rad] */
    double *phi;         /* n, azimuth [rad] */
    double *basis;       /* 9 x n, a row a component: normal, tangent1, tangent2 (row k of node i: basis[k n + i]) */
} hw_mesh;

void hw_cup_pole(double anteversion, double inclination, int right, double out[3]);
void hw_cup_frame(double anteversion, double inclination, int right, double frame[9]);
int hw_mesh_build(hw_mesh *m, double radius, double resolution, double anteversion, double inclination,
                  int right, double coverage, char *err);
void hw_mesh_free(hw_mesh *m);
long hw_mesh_size(double resolution, double coverage);   /* nodes the mesh will have, before building */

/* ---------------------------------------------------------------- contact (contact.c) */
enum { HW_FITTED, HW_ELASTIC_FOUNDATION, HW_HERTZ, HW_WORN_ELASTIC_FOUNDATION };
enum { HW_SHAPE_POWER, HW_SHAPE_LINEAR };

typedef struct {
    double load, p_max, psi_max, exponent, eccentricity;
    int extrapolated;
} hw_patch;

typedef struct {
    int kind, shape, field;
    double cup_radius, clearance, thickness, modulus, youngs; /* modulus: constrained K [Pa] */
    double effective_radius, effective_modulus, load_limit; /* hertz */
    const hw_table *table;                                  /* fitted */
    double *ln_load, *ln_p, *ln_psi;
    int rows;
} hw_contact;

int hw_make_contact_model(hw_contact *c, const hw_params *p, char *err);
void hw_contact_free(hw_contact *c);
int hw_contact_patch(const hw_contact *c, double load, hw_patch *out, char *err);
double hw_contact_pressure(const hw_contact *c, double cos_psi, const hw_patch *patch);
/* the pressure law with a patch's invariants (cos psi_max, sin^2 psi_max) computed once, for node loops */
typedef struct { int none, linear; double p_max, exponent, cm, s2max; } hw_pressure_shape;
void hw_pressure_prepare(const hw_contact *c, const hw_patch *patch, hw_pressure_shape *out);
double hw_pressure_of(const hw_pressure_shape *q, double cos_psi);
void hw_contact_validity(const hw_contact *c, char *out, size_t size);
double hw_elastic_foundation_compression(const hw_contact *c, double load);
int hw_worn_solve_field(const hw_contact *c, const double load[3], const hw_mesh *mesh, const double *depth,
                        const double *guess, double *p, double e[3], char *err);

/* ---------------------------------------------------------------- laws (laws.c) */
enum { HW_ARCHARD, HW_LIU };
typedef struct {
    const char *name;
    int kind;
    double cs_low, cs_high, p_low, p_high;
} hw_law;
extern const hw_law HW_LAWS[HW_N_LAWS];   /* generated: name, kind, ranges */
int hw_law_evaluate(int law, const double *cs, const double *p, double ra, int n, double *k, char *err);

/* ---------------------------------------------------------------- kernels (kernels.c) */
enum { HW_WEIGHT_SIMPLIFIED, HW_WEIGHT_PRESSURE, HW_WEIGHT_FRICTION };
/* several threads over the nodes (the library's batch runs, library.c): run(pool, job, ctx) calls
 * job(ctx, part, parts) once for each part = 0..parts-1, side by side, and returns when all have; an
 * accumulator whose run is NULL (the FMU's) does every part itself. Each part computes its own nodes and
 * the sums over nodes are taken after, in node order: the numbers do not depend on the parts. */
#define HW_MAX_PARTS 16
typedef void (*hw_job_fn)(void *ctx, int part, int parts);
typedef struct {
    void (*run)(void *pool, hw_job_fn job, void *ctx);
    void *pool;
    int parts;
} hw_parallel;

/* the nodes a step loads, in node order: index, the pressure's shape and the pressure [Pa]; n of them */
typedef struct {
    int n;
    int *index;
    double *shape, *p;
} hw_contact_nodes;
void hw_step_matrix(const double u[3], const double omega[3], const double g[3], double r, double y[27]);
int hw_vector_path(int want);
void hw_pow_shape_path(const double *base, int n, double e, double *out, int path);   /* out may be base */
void hw_patch_nodes(const hw_mesh *m, const double u[3], int shape, double cos_max, double s2max, double exponent,
                    int path, const hw_parallel *par, hw_contact_nodes *out);
void hw_nodes_pressure(hw_contact_nodes *cn, int shape, double p_max, double cos_max);
/* a loaded node's pressure [Pa] from its shape w (hw_patch_nodes): base.power_law_pressure, linear_pressure */
static inline double hw_shape_pressure(int shape, double p_max, double w, double cos_max) {
    return shape == HW_SHAPE_POWER ? p_max * w : p_max * w / (1.0 - cos_max);
}
void hw_field_nodes(const double *field_p, int n, hw_contact_nodes *out);
double hw_integrate_kernel(const hw_mesh *m, const double y[27], const hw_contact_nodes *cn, int weighting,
                           int relative, double friction, double h, int path, const hw_parallel *par,
                           double *integrals, unsigned char *touched, double carried[3]);
double hw_cross_shear(double m11, double m12, double m22);

/* ---------------------------------------------------------------- state (mirrors hipwear.model.state) */
typedef struct {
    double time, load, p_max, psi_max, contact_area, rim_load;
    int edge_loading;
    double contact_centre[3];
} hw_step_state;

typedef struct {
    double *integrals;          /* 6 x n: A, S, P, M11, M12, M22 */
    unsigned char *touched;     /* n */
    double t_cycle, edge_time, extrap_time, nominal_pressure_time, loaded_time;
    long long steps;            /* steps integrated into the running cycle */
} hw_cycle_integrals;

typedef struct {
    double *wear_depth;         /* laws x n */
    double *geometry_depth, *creep_depth;
    double time;
    int has_centre;
    double centre_prev[3];
    long long cycles_completed;
    int has_last;
    double *last_cs, *last_p_mean, *last_sliding, *last_pv;  /* the last cycle's maps */
    unsigned char *last_touched;
    hw_step_state current;
    int warned_extrapolation, warned_outward;
    double since_update;
    /* how cycles are cut (cycle_marks.c): first cycle begun, the time before it, the last cycle's length,
       the heel-strike detector (load range seen, armed, last strike) and the clock's mismatch said */
    int cycle_started, strike_armed, warned_period;
    double partial_time, last_cycle_duration, load_min, load_max, last_strike;
} hw_run_state;

typedef struct {
    hw_params params;
    hw_mesh mesh;
    hw_contact contact;
    double cycles_per_period;
    int geometry;               /* law index of the geometry law */
    double pole[3];
    int weighting, relative, nominal, rescale;
    int cycle_mode;             /* HW_MODE_PERIOD, HW_MODE_MASTER, HW_MODE_LOAD */
    int vector_path;            /* the copy of the vector blocks this processor runs (hw_vector_path) */
    unsigned char *rim_band;
} hw_setup;

typedef struct {
    double f, load[3], u[3], y[27], from_pole, rim_cut;
    int has_rim_cut;
    hw_patch patch;
    double *field_p;            /* a field model's nodal pressure, else NULL */
    const hw_contact_nodes *nodes;   /* the nodes the step loads, their pressure (the accumulator's) */
} hw_step_plan;

typedef void (*hw_notice_fn)(void *env, const char *text);

/* what the last cycle end computed beside the run state (not part of a saved state: a report for the
 * library's batch run, library.c): the cycle's length, its time at the rim and extrapolated [s], the
 * nominal pressure the laws saw [Pa] and each law's wear depth of that one cycle (laws x n [m], in
 * scratch2: valid until the next cycle end) */
typedef struct {
    double period, edge_time, extrap_time, nominal;
    const double *depth;
} hw_cycle_report;

typedef struct {
    hw_setup setup;
    hw_cycle_integrals cycle;
    hw_run_state run;
    double *scratch;            /* n: field pressure */
    double *scratch2;           /* n: per-node work */
    hw_contact_nodes nodes;     /* the step's loaded nodes (work space: not part of a saved state) */
    hw_parallel parallel;       /* threads over the nodes (library.c's; zero: this thread alone) */
    hw_notice_fn notice;
    void *notice_env;
    hw_cycle_report closed;     /* the last cycle end's report (library.c reads it) */
} hw_accumulator;

/* step.c */
int hw_validate_step(double dt, const double load[3], const double omega[3], char *err);
int hw_plan_step(hw_accumulator *a, double dt, const double lv[3], const double wv[3], double f, hw_patch patch,
                 hw_step_plan *plan, char *err);
void hw_rim_rule(const hw_setup *s, const hw_contact_nodes *nodes, hw_patch *patch, const double u[3], double f,
                 double from_pole, double *rim_cut, int *has_rim_cut);
double hw_integrate(hw_accumulator *a, double h, const hw_step_plan *plan, double carried[3]);
void hw_record_step(hw_accumulator *a, const hw_step_plan *plan, double area, const double carried[3],
                    double time_in_step, int *edge, int *extrapolated);

/* cycle_marks.c */
enum { HW_MODE_PERIOD, HW_MODE_MASTER, HW_MODE_LOAD };
void hw_heel_strike(const hw_run_state *run, double f, int *strike, double *low, double *high, int *armed);
int hw_check_marks(const hw_accumulator *a, double dt, int mark, char *err);
int hw_period_notice(hw_run_state *run, double period, double dt, char *out, size_t size);
int hw_integrate_clocked(hw_accumulator *a, double dt, const hw_step_plan *plan, int *closed, char *err);
int hw_integrate_marked(hw_accumulator *a, double dt, const hw_step_plan *plan, int mark, int *closed, char *err);

/* cycle.c */
void hw_clear_cycle(hw_accumulator *a);
int hw_close_cycle(hw_accumulator *a, char *err);
double hw_creep_depth(double p_mean, double wear, double cycles, const hw_params *p);
void hw_penetration(const double *wear, const double *creep, int n, double *total, double *creep_part);
double hw_cross_shear_mean(const hw_accumulator *a);

/* accumulator.c */
int hw_accumulator_init(hw_accumulator *a, const hw_params *p, double cycles_per_period, const char *geometry_law,
                        char *err);
void hw_accumulator_free(hw_accumulator *a);
void hw_accumulator_reset(hw_accumulator *a, int zero_arrays);   /* the run as it begins, set-up kept */
int hw_accumulator_step(hw_accumulator *a, double dt, const double load[3], const double omega[3], int new_cycle,
                        int *closed, char *err);
int hw_accumulator_probe(const hw_accumulator *a, const double load[3], hw_step_state *out, char *err);
double hw_wear_depth_max(const hw_accumulator *a, int law);
double hw_wear_volume(const hw_accumulator *a, int law);
int hw_worn_through(const hw_accumulator *a, int law);
int hw_references(const hw_accumulator *a, const char **keys, int max);
int hw_law_index(const char *name);
long long hw_step_work(const hw_accumulator *a, double dt);   /* node-steps a step of dt costs */

/* output.c */
void hw_repr(double x, char *out, size_t size);       /* Python's repr of a float */
void hw_repr_str(const char *s, char *out, size_t size);
int hw_write_maps(const hw_accumulator *a, const char *path, char *err);
int hw_check_output_path(const char *path, char *err);

/* state.c: the FMU state as bytes (written by hw_buf_put_*, read back only after every check) */
typedef struct {
    unsigned char *data;
    size_t size, cap, pos;
    int failed;
} hw_buf;
void hw_buf_put(hw_buf *b, const void *src, size_t n);
void hw_buf_put_i64(hw_buf *b, long long v);
void hw_buf_put_f64(hw_buf *b, double v);
int hw_buf_get(hw_buf *b, void *dst, size_t n);
int hw_buf_get_i64(hw_buf *b, long long *v);
int hw_buf_get_f64(hw_buf *b, double *v);
size_t hw_accumulator_state_size(int nodes);
void hw_accumulator_save(const hw_accumulator *a, hw_buf *b);
int hw_accumulator_check_saved(hw_buf *b, int nodes, char *err);   /* reads and checks, changes nothing */
void hw_accumulator_load(hw_accumulator *a, hw_buf *b);           /* after a successful check */

#endif
