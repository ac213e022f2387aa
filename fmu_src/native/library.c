/* hipwear.model.simulation's step loop in C: the way the library runs the core HipWear.fmu carries.
 *
 * hipwear.fmi.native_core compiles this file with the core (no FMI glue) into a shared library of the
 * host and calls it through ctypes: one accumulator per run (hw_lib_open), one call per simulated
 * cycle that steps it through the cycle's held samples and records each step's contact (hw_lib_cycle),
 * or one call per part of a whole trial that steps it as simulate_trial does (hw_lib_trial), then the
 * maps, the accumulated wear and the notices read back (hw_lib_maps, hw_lib_note). The
 * arithmetic is the FMU's: hw_accumulator_step, step for step. Units SI. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hw_model.h"

#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#define HW_LIB_POOL 1
#endif

#if defined(_WIN32)
#define HW_LIB_API __declspec(dllexport)
#else
#define HW_LIB_API __attribute__((visibility("default")))
#endif

#define HW_LIB_NOTES 16
#define HW_LIB_TRACE 10   /* per step: time, load, p_max, psi_max, area, edge, rim load, centre x y z */
#define HW_LIB_REPORT 5   /* per cycle: period, edge time, extrapolated time, nominal pressure, closed */
#define HW_LIB_TRIAL (6 + 2 * HW_N_LAWS)   /* per trial step (hw_lib_trial) */

#if defined(HW_LIB_POOL)
/* the threads of one run (hw_lib_threads .. hw_lib_close): parts - 1 workers and the caller. A job is
 * handed over by a generation count; each side spins a while (a step's serial work is tens of
 * microseconds, a sleeping thread's wake-up as long) before it sleeps on a condition variable. */
#define HW_POOL_SPIN 2000
typedef struct hw_pool hw_pool;
typedef struct {
    hw_pool *pool;
    int part;
} hw_worker;
struct hw_pool {
    pthread_t threads[HW_MAX_PARTS];
    hw_worker workers[HW_MAX_PARTS];
    int parts, quit, pending, sleepers, waiting;
    unsigned long generation;
    hw_job_fn job;
    void *ctx;
    pthread_mutex_t mutex;
    pthread_cond_t go, done;
};

static void relax(void) {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    __asm__ volatile("yield");
#endif
}

static void *pool_worker(void *arg) {
    hw_worker *w = arg;
    hw_pool *p = w->pool;
    unsigned long seen = 0;
    for (;;) {
        for (int k = 0; k < HW_POOL_SPIN && __atomic_load_n(&p->generation, __ATOMIC_ACQUIRE) == seen &&
                        !__atomic_load_n(&p->quit, __ATOMIC_ACQUIRE); k++)
            relax();
        if (__atomic_load_n(&p->generation, __ATOMIC_ACQUIRE) == seen) {
            pthread_mutex_lock(&p->mutex);
            p->sleepers++;
            while (__atomic_load_n(&p->generation, __ATOMIC_ACQUIRE) == seen && !p->quit)
                pthread_cond_wait(&p->go, &p->mutex);
            p->sleepers--;
            int quit = p->quit && __atomic_load_n(&p->generation, __ATOMIC_ACQUIRE) == seen;
            pthread_mutex_unlock(&p->mutex);
            if (quit) return NULL;
        }
        seen = __atomic_load_n(&p->generation, __ATOMIC_ACQUIRE);
        p->job(p->ctx, w->part, p->parts);
        if (__atomic_sub_fetch(&p->pending, 1, __ATOMIC_ACQ_REL) == 0) {
            pthread_mutex_lock(&p->mutex);
            if (p->waiting) pthread_cond_signal(&p->done);
            pthread_mutex_unlock(&p->mutex);
        }
    }
}

static void pool_run(void *pool, hw_job_fn job, void *ctx) {
    hw_pool *p = pool;
    p->job = job;
    p->ctx = ctx;
    __atomic_store_n(&p->pending, p->parts - 1, __ATOMIC_RELEASE);
    __atomic_add_fetch(&p->generation, 1, __ATOMIC_ACQ_REL);   /* publishes job and ctx */
    pthread_mutex_lock(&p->mutex);
    if (p->sleepers) pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mutex);
    job(ctx, 0, p->parts);   /* the caller is part 0 */
    for (int k = 0; k < HW_POOL_SPIN && __atomic_load_n(&p->pending, __ATOMIC_ACQUIRE) > 0; k++) relax();
    if (__atomic_load_n(&p->pending, __ATOMIC_ACQUIRE) > 0) {
        pthread_mutex_lock(&p->mutex);
        p->waiting = 1;
        while (__atomic_load_n(&p->pending, __ATOMIC_ACQUIRE) > 0) pthread_cond_wait(&p->done, &p->mutex);
        p->waiting = 0;
        pthread_mutex_unlock(&p->mutex);
    }
}

static void pool_stop(hw_pool *p, int started) {
    pthread_mutex_lock(&p->mutex);
    __atomic_store_n(&p->quit, 1, __ATOMIC_RELEASE);
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mutex);
    for (int k = 1; k <= started; k++) pthread_join(p->threads[k], NULL);
    pthread_mutex_destroy(&p->mutex);
    pthread_cond_destroy(&p->go);
    pthread_cond_destroy(&p->done);
    free(p);
}
#endif

typedef struct {
    hw_accumulator acc;
    char notes[HW_LIB_NOTES][HW_MSG];
    int n_notes;
#if defined(HW_LIB_POOL)
    hw_pool *pool;
#endif
} hw_lib;

static void lib_notice(void *env, const char *text) {
    hw_lib *l = env;
    if (l->n_notes < HW_LIB_NOTES) {
        strncpy(l->notes[l->n_notes], text, HW_MSG - 1);
        l->notes[l->n_notes][HW_MSG - 1] = '\0';
        l->n_notes++;
    }
}

/* the interface's own version: the Python side refuses a library of another layout */
HW_LIB_API int hw_lib_abi(void) { return 5; }
HW_LIB_API int hw_lib_laws(void) { return HW_N_LAWS; }
HW_LIB_API int hw_lib_variables(void) { return HW_N_VARIABLES; }

/* an accumulator for the parameters given as FMU variable values (r, b, s indexed by value
 * reference, hw_params_from_values); NULL with err set where it cannot be made */
HW_LIB_API hw_lib *hw_lib_open(const double *r, const int *b, char *const *s, double cycles_per_period,
                               const char *geometry_law, char *err) {
    hw_lib *l = calloc(1, sizeof *l);
    if (!l) {
        strcpy(err, "not enough memory for the native core");
        return NULL;
    }
    hw_params p;
    hw_params_from_values(&p, r, b, s);
    if (hw_accumulator_init(&l->acc, &p, cycles_per_period, geometry_law, err)) {
        free(l);
        return NULL;
    }
    l->acc.notice = lib_notice;
    l->acc.notice_env = l;
    return l;
}

/* run the node passes on `threads` threads (this one and threads - 1 more, at most HW_MAX_PARTS; the
 * numbers do not depend on it); returns the threads the run has: 1 where no more can be started here */
HW_LIB_API int hw_lib_threads(hw_lib *l, int threads) {
#if defined(HW_LIB_POOL)
    if (l->pool || threads < 2) return l->pool ? l->pool->parts : 1;
    if (threads > HW_MAX_PARTS) threads = HW_MAX_PARTS;
    hw_pool *p = calloc(1, sizeof *p);
    if (!p) return 1;
    pthread_mutex_init(&p->mutex, NULL);
    pthread_cond_init(&p->go, NULL);
    pthread_cond_init(&p->done, NULL);
    p->parts = threads;
    for (int k = 1; k < threads; k++) {
        p->workers[k].pool = p;
        p->workers[k].part = k;
        if (pthread_create(&p->threads[k], NULL, pool_worker, &p->workers[k]) != 0) {
            pool_stop(p, k - 1);   /* fewer threads than asked: none but this one */
            return 1;
        }
    }
    l->pool = p;
    l->acc.parallel.run = pool_run;
    l->acc.parallel.pool = p;
    l->acc.parallel.parts = threads;
    return threads;
#else
    (void)l;
    (void)threads;
    return 1;
#endif
}

HW_LIB_API void hw_lib_close(hw_lib *l) {
    if (!l) return;
#if defined(HW_LIB_POOL)
    if (l->pool) pool_stop(l->pool, l->pool->parts - 1);
#endif
    hw_accumulator_free(&l->acc);
    free(l);
}

/* the run as it began at hw_lib_open (nothing stepped, no notice said), its mesh, contact model, arrays
 * and threads kept: a second run of the same parameters without building them again */
HW_LIB_API void hw_lib_reset(hw_lib *l) {
    hw_accumulator_reset(&l->acc, 1);
    l->n_notes = 0;
}

HW_LIB_API int hw_lib_nodes(const hw_lib *l) { return l->acc.setup.mesh.n; }
HW_LIB_API long long hw_lib_cycles(const hw_lib *l) { return l->acc.run.cycles_completed; }

/* step through `steps` held samples (dt [s], load [N] and omega [rad/s] as steps x 3); trace gets
 * HW_LIB_TRACE numbers per step (the step's contact, as run.current after it), report the last cycle
 * end's HW_LIB_REPORT numbers. Returns the cycles closed, or -1 with err (the step that failed
 * changed nothing; the steps before it stand). */
HW_LIB_API int hw_lib_cycle(hw_lib *l, int steps, const double *dt, const double *load, const double *omega,
                            double *trace, double *report, char *err) {
    hw_accumulator *a = &l->acc;
    int closed_total = 0;
    for (int k = 0; k < steps; k++) {
        int closed = 0;
        if (hw_accumulator_step(a, dt[k], load + 3 * k, omega + 3 * k, 0, &closed, err)) return -1;
        closed_total += closed;
        const hw_step_state *c = &a->run.current;
        double row[HW_LIB_TRACE] = {c->time, c->load, c->p_max, c->psi_max, c->contact_area, (double)c->edge_loading,
                                    c->rim_load, c->contact_centre[0], c->contact_centre[1], c->contact_centre[2]};
        memcpy(trace + (size_t)HW_LIB_TRACE * k, row, sizeof row);
    }
    double rep[HW_LIB_REPORT] = {a->closed.period, a->closed.edge_time, a->closed.extrap_time, a->closed.nominal,
                                 (double)closed_total};
    memcpy(report, rep, sizeof rep);
    return closed_total;
}

/* the worn surface the run's field contact model solves on: n depths [m] (a mix's activities share the
 * surface they all wore, hipwear.studies.mix; WearAccumulator.run_state.geometry_depth set) */
HW_LIB_API void hw_lib_set_geometry(hw_lib *l, const double *depth) {
    memcpy(l->acc.run.geometry_depth, depth, sizeof(double) * (size_t)l->acc.setup.mesh.n);
}

/* set the run's clock [s] before its first step (a trial's first sample time: its notices name the trial's
 * times, as WearAccumulator.run_state.time) */
HW_LIB_API void hw_lib_clock(hw_lib *l, double t) { l->acc.run.time = t; }

/* step through `steps` samples of a trial as hipwear.model.trial.simulate_trial does (dt [s], load [N] and
 * omega [rad/s] as steps x 3; mark[k] nonzero: a cycle starts at step k, for cycle_mode 'master'). Row k
 * of out (HW_LIB_TRIAL numbers) after step k: the cycles it closed, whether a cycle is running, the last
 * cycle's length [s], the last cycle's area-weighted mean CS, the time in the running cycle and before the
 * first [s], then for each law the last closed cycle's V [m^3] and h_max [m] of cycles_per_period times
 * its depth (0 where the step closed none). Returns the cycles closed, or -1 with err (the step that failed
 * changed nothing; the steps before it stand). */
HW_LIB_API int hw_lib_trial(hw_lib *l, int steps, const double *dt, const double *load, const double *omega,
                            const int *mark, double *out, char *err) {
    hw_accumulator *a = &l->acc;
    const hw_mesh *m = &a->setup.mesh;
    int closed_total = 0;
    for (int k = 0; k < steps; k++) {
        int closed = 0;
        if (hw_accumulator_step(a, dt[k], load + 3 * k, omega + 3 * k, mark[k], &closed, err)) return -1;
        closed_total += closed;
        double *row = out + (size_t)HW_LIB_TRIAL * k;
        memset(row, 0, sizeof(double) * HW_LIB_TRIAL);
        row[0] = closed;
        row[1] = a->run.cycle_started;
        row[2] = a->run.last_cycle_duration;
        row[3] = hw_cross_shear_mean(a);
        row[4] = a->cycle.t_cycle;
        row[5] = a->run.partial_time;
        if (!closed || !a->closed.depth) continue;
        for (int law = 0; law < HW_N_LAWS; law++) {   /* hipwear.model.sums.weighted_sum and max of the scaled depth */
            const double *d = a->closed.depth + (size_t)law * m->n;
            double v = 0.0, top = -INFINITY;
            for (int i = 0; i < m->n; i++) {
                double h = a->setup.cycles_per_period * d[i];
                v += h * m->area[i];
                if (h > top) top = h;
            }
            row[6 + law] = v;
            row[6 + HW_N_LAWS + law] = top;
        }
    }
    return closed_total;
}

/* the accumulated wear (laws x n), the last cycle's per-law depth (laws x n) and maps, the worn surface
 * and creep [m] */
HW_LIB_API void hw_lib_maps(const hw_lib *l, double *wear, double *cycle_depth, double *cs, double *p_mean,
                            double *sliding, double *pv, unsigned char *touched, double *geometry, double *creep) {
    const hw_accumulator *a = &l->acc;
    size_t n = (size_t)a->setup.mesh.n;
    memcpy(wear, a->run.wear_depth, sizeof(double) * HW_N_LAWS * n);
    if (a->closed.depth) memcpy(cycle_depth, a->closed.depth, sizeof(double) * HW_N_LAWS * n);
    memcpy(cs, a->run.last_cs, sizeof(double) * n);
    memcpy(p_mean, a->run.last_p_mean, sizeof(double) * n);
    memcpy(sliding, a->run.last_sliding, sizeof(double) * n);
    memcpy(pv, a->run.last_pv, sizeof(double) * n);
    memcpy(touched, a->run.last_touched, n);
    memcpy(geometry, a->run.geometry_depth, sizeof(double) * n);
    memcpy(creep, a->run.creep_depth, sizeof(double) * n);
}

/* the k-th notice said so far (NULL past the last) */
HW_LIB_API const char *hw_lib_note(const hw_lib *l, int k) { return k >= 0 && k < l->n_notes ? l->notes[k] : NULL; }

/* base^e for n bases as the core's pressure computes it (hw_pow_shape_path) by the copy `path` asks for (0 the
 * processor's best, 1 the baseline's, 2 AVX2); returns the copy that ran, 0 where the one asked for is not
 * here (nothing computed). For the tests, which hold it to numpy's power and the copies to each other. */
HW_LIB_API int hw_lib_pow(int n, const double *base, double e, double *out, int path) {
    int ran = hw_vector_path(path);
    if (ran) hw_pow_shape_path(base, n, e, out, ran);
    return ran;
}
