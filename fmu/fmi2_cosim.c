/* FMI 2.0 co-simulation wrapper shared by every model the gluondiag exporter builds.
 *
 * The model itself comes from two generated files: model.c (CasADi code of the sorted explicit
 * ODE) and model.h (sizes, variable tables). The wrapper integrates
 *   slow part  x_s' = f(t, x_s, u)            classic RK4 at step H (SOLVER_SLOW_STEP),
 *   fast part  x_f' = A x_f + b(t, x_s, u)    exact discretisation at step h (SOLVER_FAST_STEP):
 *              x_f <- Phi x_f + Gamma b(t_mid), Phi = exp(A h), Gamma = int_0^h exp(A s) ds,
 *              m <= FAST_GROUP consecutive full steps at once (the same sum, in one product:
 *              x_f <- Phi^m x_f + sum_i Phi^(m-1-i) Gamma b_i),
 * with x_s Hermite-interpolated inside each slow step. The outputs' smooth slow part (the cut
 * values, model_outputs_slow) is evaluated at the ends of each slow step and interpolated
 * linearly; the rest of the outputs at each output instant. The fast forces of the full steps,
 * and (in gluondiag_do_steps) the part of the outputs that does not read x_f, are evaluated
 * MODEL_FORCE_LANES fast steps and MODEL_PRE_LANES output instants at a time by the model's
 * *_lanes functions (the same bits) and cached for
 * the current slow segment. Inputs come either from the importer
 * (motion = 0, held over each doStep, as FMI prescribes) or from an embedded motion table
 * (motion = 1, 2: resources/motion_<k>.bin, evaluated at any time, repeating with its period).
 *
 * Compiled with -DGLUONDIAG_PROFILE, the wrapper times its blocks (benchmarks/bench_plant.py).
 */
#ifdef GLUONDIAG_PROFILE
#define _POSIX_C_SOURCE 199309L
#include <time.h>
#endif
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"

/* full fast steps taken in one product; GROUP_OFFSET(m): where the matrix of m steps begins */
#define FAST_GROUP 5
#define GROUP_OFFSET(m) (N_FAST * (((m) - 1) * N_FAST + N_FAST_FORCE * ((m) - 1) * (m) / 2))
#define GROUP_DOUBLES GROUP_OFFSET(FAST_GROUP + 1)

typedef enum { ST_INSTANTIATED, ST_INIT, ST_STEP, ST_TERMINATED, ST_ERROR } State;

typedef struct {
    int rows;        /* samples of one period, both ends included */
    double dt;       /* sample interval [s] */
    double period;   /* [s]; 0: not periodic, hold the end values */
    double *data;    /* rows x TABLE_COLS: q, qd, qdd, tau_ff per joint */
} Table;

typedef struct {
    /* everything that fmi2GetFMUstate copies comes first */
    State state;
    double p[N_PARAMS];
    int motion;
    double slow_step, fast_step;
    double u_ext[N_INPUTS];
    double start_time, time;
    double t0, t1, xs0[N_SLOW], xs1[N_SLOW], d0[N_SLOW], d1[N_SLOW];
    double cut0[N_CUT], cut1[N_CUT];  /* cut values of the outputs at t0 and t1 */
    double xf[N_FAST];
    double y[N_OUTPUTS];
    double pc[N_PC];
    double A[N_FAST * N_FAST], PhiGamma[N_FAST * (N_FAST + N_FAST_FORCE)];
    int outputs_valid;
    int custom_table; /* motion 0 reads tables[0], set by gluondiag_set_table, not the inputs */
    /* not copied: */
    fmi2CallbackFunctions cb;
    char name[256];  /* a copy: the importer's string may not outlive fmi2Instantiate */
    int logging;
    double w[MODEL_WORK];
    long long int iw[MODEL_IWORK];
    /* matrices of the last two partial step sizes (output grids off the fast-step grid) */
    double part_h[2];
    double PhiGamma_part[2][N_FAST * (N_FAST + N_FAST_FORCE)];
    int part_next;
    /* by m = 1..FAST_GROUP, the columns of [Phi^m | Phi^(m-1) Gamma_b | ... | Gamma_b] at the
     * fast step group_h */
    double group_h;
    double group[GROUP_DOUBLES];
    /* b of the full steps force_k0 .. force_k0 + MODEL_FORCE_LANES - 1 of the current segment
     * (element i of step force_k0 + l at i * MODEL_FORCE_LANES + l), valid while force_cached */
    int force_cached;
    double force_k0;
    double force_cache[N_FAST_FORCE * MODEL_FORCE_LANES];
    /* the inputs and the time-only part of the slow right-hand side at rhs_t, while rhs_cached */
    int rhs_cached;
    double rhs_t, rhs_u[N_INPUTS], rhs_pre[N_RHS_PRE];
    /* the outputs' early part at the output instants pre_times of the current segment (output
     * interval output_dt, set by gluondiag_do_steps; 0: none), valid while pre_cached */
    double output_dt;
    int pre_cached;
    double pre_times[MODEL_PRE_LANES];
    double pre_cache[N_PRE * MODEL_PRE_LANES];
    Table tables[N_MOTIONS + 1];
    char resources[4096];
} Instance;

#define COPIED_BYTES offsetof(Instance, cb)

#ifdef GLUONDIAG_PROFILE
/* seconds in: the slow segments, the fast force, the fast exponential step, the outputs, and
 * all of gluondiag_do_steps; read (and reset) by gluondiag_profile */
enum { PROFILE_SLOW, PROFILE_FORCE, PROFILE_EXPONENTIAL, PROFILE_OUTPUTS, PROFILE_TOTAL, N_PROFILE };
static double profile_seconds[N_PROFILE];
static double profile_now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
#define PROFILED(block, ...) do { double start_ = profile_now(); __VA_ARGS__; \
    profile_seconds[block] += profile_now() - start_; } while (0)
FMI2_Export void gluondiag_profile(double seconds[N_PROFILE]) {
    memcpy(seconds, profile_seconds, sizeof profile_seconds);
    memset(profile_seconds, 0, sizeof profile_seconds);
}
#else
#define PROFILED(block, ...) __VA_ARGS__
#endif

static const char *STATE_NAMES[] = {"instantiated", "initialization mode", "step mode",
                                    "terminated", "error"};

static void logf_(Instance *c, fmi2Status status, const char *category, const char *fmt, ...) {
    char buffer[1024];
    va_list args;
    if (!c || (!c->logging && status == fmi2OK)) return;
    va_start(args, fmt);
    vsnprintf(buffer, sizeof buffer, fmt, args);
    va_end(args);
    if (c->cb.logger) c->cb.logger(c->cb.componentEnvironment, c->name, status, category, "%s", buffer);
}

#define FAIL(c, ...) (logf_((c), fmi2Error, "logStatusError", __VA_ARGS__), fmi2Error)

static int allowed(Instance *c, const char *function, int mask) {
    if (c == NULL) return 0;
    if (mask & (1 << c->state)) return 1;
    FAIL(c, "%s: not allowed in state '%s'", function, STATE_NAMES[c->state]);
    return 0;
}
#define M_INST (1 << ST_INSTANTIATED)
#define M_INIT (1 << ST_INIT)
#define M_STEP (1 << ST_STEP)
#define M_TERM (1 << ST_TERMINATED)
#define M_ERR (1 << ST_ERROR)

/* ---------------------------------------------------------------- CasADi calls */

typedef int (*casadi_fn)(const double **arg, double **res, long long int *iw, double *w, int mem);

static void call(Instance *c, casadi_fn f, const double **arg, double **res) {
    f(arg, res, c->iw, c->w, 0);
}

/* ---------------------------------------------------------------- embedded motions */

static int load_table(Instance *c, int k) {
    char path[4200];
    FILE *f;
    double header[3];
    Table *t = &c->tables[k];
    if (t->data) return 1;
    snprintf(path, sizeof path, "%s/motion_%d.bin", c->resources, k);
    f = fopen(path, "rb");
    if (!f) return 0;
    if (fread(header, sizeof(double), 3, f) != 3 || header[0] < 2 || header[1] <= 0) {
        fclose(f);
        return 0;
    }
    t->rows = (int)header[0];
    t->dt = header[1];
    t->period = header[2];
    t->data = (double *)malloc(sizeof(double) * t->rows * TABLE_COLS);
    if (!t->data || fread(t->data, sizeof(double), (size_t)t->rows * TABLE_COLS, f) != (size_t)t->rows * TABLE_COLS) {
        free(t->data);
        t->data = NULL;
        fclose(f);
        return 0;
    }
    fclose(f);
    return 1;
}

/* Rows in the period of a table whose period is a whole number of its steps (rows 0 and n are
 * then the same instant); 0 for any other table, whose rows are not continued past its ends. */
static int period_rows(const Table *t) {
    double n = t->period > 0 ? floor(t->period / t->dt + 0.5) : 0;
    return n >= 1 && fabs(n * t->dt - t->period) <= 1e-9 * t->period ? (int)n : 0;
}

/* Reference, speed and feed-forward of a table at time t: cubic Hermite for q and qd (their
 * derivatives are in the table), and for the torque with the slopes of the neighbouring rows
 * (Catmull-Rom: central differences; one-sided at the ends of a table that does not wrap),
 * which linear interpolation would make the arm's largest input error. */
static void table_inputs(const Table *t, double time, double *u) {
    double end = (t->rows - 1) * t->dt, tm, s, h00, h10, h01, h11;
    int k, j, n = period_rows(t);
    const double *a, *b, *before = NULL, *after = NULL;
    if (t->period > 0) {
        tm = fmod(time, t->period);
        if (tm < 0) tm += t->period;
    } else {
        tm = time < 0 ? 0 : (time > end ? end : time);
    }
    k = (int)floor(tm / t->dt);
    if (k >= t->rows - 1) k = t->rows - 2;
    s = tm / t->dt - k;
    a = t->data + (size_t)k * TABLE_COLS;
    b = a + TABLE_COLS;
    if (k >= 1) before = a - TABLE_COLS;
    else if (n) before = t->data + (size_t)(k - 1 + n) * TABLE_COLS;
    if (n && k + 2 > n) after = t->data + (size_t)(k + 2 - n) * TABLE_COLS;
    else if (k + 2 <= t->rows - 1) after = b + TABLE_COLS;
    h00 = (1 + 2 * s) * (1 - s) * (1 - s);
    h10 = s * (1 - s) * (1 - s);
    h01 = s * s * (3 - 2 * s);
    h11 = s * s * (s - 1);
    for (j = 0; j < N_INPUTS; j++) {
        int col = INPUT_COLUMN[j], group = col / N_JOINTS;
        if (group == 0 || group == 1) { /* q (derivative qd) or qd (derivative qdd) */
            int dcol = col + N_JOINTS;
            u[j] = h00 * a[col] + h10 * t->dt * a[dcol] + h01 * b[col] + h11 * t->dt * b[dcol];
        } else { /* tau_ff, stored after qdd; its slopes times dt */
            int tcol = col + N_JOINTS;
            double chord = b[tcol] - a[tcol];
            double slope_a = before ? 0.5 * (b[tcol] - before[tcol]) : chord;
            double slope_b = after ? 0.5 * (after[tcol] - a[tcol]) : chord;
            u[j] = h00 * a[tcol] + h10 * slope_a + h01 * b[tcol] + h11 * slope_b;
        }
    }
}

static void inputs_at(Instance *c, double time, double *u) {
    if (c->motion == 0 && !c->custom_table)
        memcpy(u, c->u_ext, sizeof(double) * N_INPUTS);
    else
        table_inputs(&c->tables[c->motion], time, u);
}

/* ---------------------------------------------------------------- integration */

/* The slow right-hand side. Its part that reads only t and the inputs (model_slow_rhs_pre: the
 * slip jitter, the reference) is kept for the last time it was evaluated at: RK4 asks for each
 * of its middle and end times twice. */
static void slow_rhs_at(Instance *c, double t, const double *xs, double *dx) {
    const double *arg[MODEL_ARG];
    double *res[MODEL_RES];
    if (!c->rhs_cached || c->rhs_t != t) {
        inputs_at(c, t, c->rhs_u);
        arg[0] = &t; arg[1] = NULL; arg[2] = c->rhs_u; arg[3] = c->p; arg[4] = c->pc;
        res[0] = c->rhs_pre;
        call(c, model_slow_rhs_pre, arg, res);
        c->rhs_t = t;
        c->rhs_cached = 1;
    }
    arg[0] = &t; arg[1] = xs; arg[2] = c->rhs_u; arg[3] = c->p; arg[4] = c->pc;
    arg[5] = c->rhs_pre;
    res[0] = dx;
    call(c, model_slow_rhs, arg, res);
}

static void rk4(Instance *c, double t, double h, const double *x, const double *k1, double *out) {
    double k2[N_SLOW], k3[N_SLOW], k4[N_SLOW], tmp[N_SLOW];
    int i;
    for (i = 0; i < N_SLOW; i++) tmp[i] = x[i] + 0.5 * h * k1[i];
    slow_rhs_at(c, t + 0.5 * h, tmp, k2);
    for (i = 0; i < N_SLOW; i++) tmp[i] = x[i] + 0.5 * h * k2[i];
    slow_rhs_at(c, t + 0.5 * h, tmp, k3);
    for (i = 0; i < N_SLOW; i++) tmp[i] = x[i] + h * k3[i];
    slow_rhs_at(c, t + h, tmp, k4);
    for (i = 0; i < N_SLOW; i++) out[i] = x[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

MODEL_WIDE static void slow_state_at(const Instance *c, double t, double *xs) {
    double H = c->t1 - c->t0, s, h00, h10, h01, h11;
    int i;
    if (H <= 0) {
        memcpy(xs, c->xs1, sizeof(double) * N_SLOW);
        return;
    }
    s = (t - c->t0) / H;
    h00 = (1 + 2 * s) * (1 - s) * (1 - s);
    h10 = s * (1 - s) * (1 - s);
    h01 = s * s * (3 - 2 * s);
    h11 = s * s * (s - 1);
    for (i = 0; i < N_SLOW; i++)
        xs[i] = h00 * c->xs0[i] + h10 * H * c->d0[i] + h01 * c->xs1[i] + h11 * H * c->d1[i];
}

static void cut_at(Instance *c, double t, const double *xs, double *cut) {
    double u[N_INPUTS];
    const double *arg[MODEL_ARG];
    double *res[MODEL_RES];
    inputs_at(c, t, u);
    arg[0] = &t; arg[1] = xs; arg[2] = c->xf; arg[3] = u; arg[4] = c->p; arg[5] = c->pc;
    res[0] = cut;
    call(c, model_outputs_slow, arg, res);
}

/* Advance the slow part by one segment, ending at the next multiple of the slow step or at
 * `limit`, whichever comes first. With inputs from the importer (held over the segment, which
 * ends at the communication point) the derivative and the cut values at t0 are recomputed with
 * the new inputs, so that every RK4 stage and the interpolant see them; with unchanged inputs
 * the derivative comes from the cache, the same bits as the last segment's end. */
static void next_segment(Instance *c, double limit) {
    double grid = c->start_time + (floor((c->t1 - c->start_time) / c->slow_step + 1e-9) + 1) * c->slow_step;
    double end = grid < limit ? grid : limit;
    memcpy(c->xs0, c->xs1, sizeof c->xs0);
    memcpy(c->d0, c->d1, sizeof c->d0);
    c->t0 = c->t1;
    c->force_cached = c->pre_cached = 0;
    if (c->motion == 0 && !c->custom_table) {
        slow_rhs_at(c, c->t0, c->xs0, c->d0);
        cut_at(c, c->t0, c->xs0, c->cut0);
    } else
        memcpy(c->cut0, c->cut1, sizeof c->cut0);
    rk4(c, c->t0, end - c->t0, c->xs0, c->d0, c->xs1);
    c->t1 = end;
    slow_rhs_at(c, c->t1, c->xs1, c->d1);
    cut_at(c, c->t1, c->xs1, c->cut1);
}

/* exp([[A, I], [0, 0]] h) = [[Phi, Gamma], [0, I]] by scaling, Taylor series and squaring. */
static void discretise(const double *A, double h, double *Phi, double *Gamma) {
    enum { N = N_FAST, M = 2 * N_FAST };
    double X[M * M], T[M * M], E[M * M], W[M * M];
    double norm = 0;
    int i, j, k, r, squarings = 0;
    memset(X, 0, sizeof X);
    for (i = 0; i < N; i++) {
        for (j = 0; j < N; j++) X[i * M + j] = A[i * N + j] * h;
        X[i * M + N + i] = h;
    }
    for (j = 0; j < M; j++) {
        double col = 0;
        for (i = 0; i < M; i++) col += fabs(X[i * M + j]);
        if (col > norm) norm = col;
    }
    while (norm > 0.5) { norm /= 2; squarings++; }
    for (i = 0; i < M * M; i++) X[i] /= ldexp(1.0, squarings);
    memset(E, 0, sizeof E);
    memset(T, 0, sizeof T);
    for (i = 0; i < M; i++) E[i * M + i] = T[i * M + i] = 1;
    for (r = 1; r <= 18; r++) { /* T <- T X / r, E += T */
        for (i = 0; i < M; i++)
            for (j = 0; j < M; j++) {
                double s = 0;
                for (k = 0; k < M; k++) s += T[i * M + k] * X[k * M + j];
                W[i * M + j] = s / r;
            }
        memcpy(T, W, sizeof T);
        for (i = 0; i < M * M; i++) E[i] += T[i];
    }
    for (r = 0; r < squarings; r++) {
        for (i = 0; i < M; i++)
            for (j = 0; j < M; j++) {
                double s = 0;
                for (k = 0; k < M; k++) s += E[i * M + k] * E[k * M + j];
                W[i * M + j] = s;
            }
        memcpy(E, W, sizeof E);
    }
    for (i = 0; i < N; i++)
        for (j = 0; j < N; j++) {
            Phi[i * N + j] = E[i * M + j];
            Gamma[i * N + j] = E[i * M + N + j];
        }
}

/* The non-zero rows of b at the middle of the step [t, t + h], into `force`. */
static void fast_force_at(Instance *c, double t, double h, double *force) {
    double mid = t + 0.5 * h, xs[N_SLOW], u[N_INPUTS];
    const double *arg[MODEL_ARG];
    double *res[MODEL_RES];
    slow_state_at(c, mid, xs);
    if (FAST_FORCE_USES_INPUTS) inputs_at(c, mid, u);
    arg[0] = &mid; arg[1] = xs; arg[2] = u; arg[3] = c->p; arg[4] = c->pc;
    res[0] = force;
    call(c, model_fast_force, arg, res);
}

/* x_f <- M z, z = [x_f; b_0; ...] (n_force forces). The matrix is stored by columns, so that
 * the product is a sum of scaled columns: independent lanes that vectorise without
 * reassociating sums. */
MODEL_WIDE static void exact_update(Instance *c, const double *columns, double *z, int n_force) {
    double next[N_FAST];
    int i, k;
    memcpy(z, c->xf, sizeof c->xf);
    memset(next, 0, sizeof next);
    for (k = 0; k < N_FAST + n_force * N_FAST_FORCE; k++) {
        const double *column = columns + k * N_FAST, zk = z[k];
        for (i = 0; i < N_FAST; i++) next[i] += column[i] * zk;
    }
    memcpy(c->xf, next, sizeof next);
}

/* One exact step of length h from t: x_f <- [Phi | Gamma_b] [x_f; b(t_mid)], Gamma_b = the
 * columns of Gamma that the non-zero rows of b act on. */
static void fast_step(Instance *c, double t, double h, const double *columns) {
    double z[N_FAST + N_FAST_FORCE];
    PROFILED(PROFILE_FORCE, fast_force_at(c, t, h, z + N_FAST));
    PROFILED(PROFILE_EXPONENTIAL, exact_update(c, columns, z, 1));
}

/* Element i of lane l of a lane-major array of `width` lanes (the *_lanes functions' layout): v[i]
 * into it, and back. */
static void to_lane(double *lanes, int width, const double *v, int n, int l) {
    int i;
    for (i = 0; i < n; i++) lanes[i * width + l] = v[i];
}

static void from_lane(double *v, const double *lanes, int width, int n, int l) {
    int i;
    for (i = 0; i < n; i++) v[i] = lanes[i * width + l];
}

/* b of MODEL_FORCE_LANES full steps from the grid point k on, in one call of the lanes function
 * (the same bits as fast_force_at at each step). Steps past the segment's end are computed
 * too, but never used: the cache is dropped with the segment. */
MODEL_WIDE static void cache_forces(Instance *c, double k0) {
    double t[MODEL_FORCE_LANES], xs[N_SLOW], xs_lanes[N_SLOW * MODEL_FORCE_LANES], u[N_INPUTS];
    double u_lanes[N_INPUTS * MODEL_FORCE_LANES];
    const double *arg[MODEL_ARG];
    double *res[MODEL_RES];
    int l;
    for (l = 0; l < MODEL_FORCE_LANES; l++) {
        t[l] = c->start_time + (k0 + l) * c->fast_step + 0.5 * c->fast_step;
        slow_state_at(c, t[l], xs);
        to_lane(xs_lanes, MODEL_FORCE_LANES, xs, N_SLOW, l);
        if (FAST_FORCE_USES_INPUTS) {
            inputs_at(c, t[l], u);
            to_lane(u_lanes, MODEL_FORCE_LANES, u, N_INPUTS, l);
        }
    }
    arg[0] = t; arg[1] = xs_lanes; arg[2] = u_lanes; arg[3] = c->p; arg[4] = c->pc;
    res[0] = c->force_cache;
    model_fast_force_lanes(arg, res);
    c->force_k0 = k0;
    c->force_cached = 1;
}

/* m full steps (m <= FAST_GROUP) from the grid point k, with b from the force cache. */
MODEL_WIDE static void fast_steps(Instance *c, double k, int m) {
    double z[N_FAST + FAST_GROUP * N_FAST_FORCE];
    int j;
    PROFILED(PROFILE_FORCE, {
        for (j = 0; j < m; j++) {
            double step = k + j;
            if (!c->force_cached || step < c->force_k0 || step >= c->force_k0 + MODEL_FORCE_LANES)
                cache_forces(c, step);
            from_lane(z + N_FAST + j * N_FAST_FORCE, c->force_cache, MODEL_FORCE_LANES,
                      N_FAST_FORCE, (int)(step - c->force_k0));
        }
    });
    PROFILED(PROFILE_EXPONENTIAL, exact_update(c, c->group + GROUP_OFFSET(m), z, m));
}

/* The group matrices of the current fast step, from PhiGamma: Phi^m = Phi Phi^(m-1); the force
 * blocks of m - 1 steps times Phi, then Gamma_b. */
static void group_matrices(Instance *c) {
    const double *phi = c->PhiGamma;
    int m, col, i, k;
    memcpy(c->group, c->PhiGamma, sizeof c->PhiGamma);
    for (m = 2; m <= FAST_GROUP; m++) {
        const double *prev = c->group + GROUP_OFFSET(m - 1);
        double *cur = c->group + GROUP_OFFSET(m);
        for (col = 0; col < N_FAST + (m - 1) * N_FAST_FORCE; col++) {
            double *out = cur + col * N_FAST;
            memset(out, 0, sizeof(double) * N_FAST);
            for (k = 0; k < N_FAST; k++)
                for (i = 0; i < N_FAST; i++) out[i] += phi[k * N_FAST + i] * prev[col * N_FAST + k];
        }
        memcpy(cur + (N_FAST + (m - 1) * N_FAST_FORCE) * N_FAST, c->PhiGamma + N_FAST * N_FAST,
               sizeof(double) * N_FAST * N_FAST_FORCE);
    }
    c->group_h = c->fast_step;
}

static void step_matrix(const double *A, double h, double *columns) {
    double Phi[N_FAST * N_FAST], Gamma[N_FAST * N_FAST];
    int i, k;
    discretise(A, h, Phi, Gamma);
    for (i = 0; i < N_FAST; i++) {
        for (k = 0; k < N_FAST; k++) columns[k * N_FAST + i] = Phi[i * N_FAST + k];
        for (k = 0; k < N_FAST_FORCE; k++)
            columns[(N_FAST + k) * N_FAST + i] = Gamma[i * N_FAST + FAST_FORCE_INDEX[k]];
    }
}

/* The inputs of the outputs' early part (model_outputs_pre) at an output instant: sample-and-
 * hold terms of the model that switch exactly at this instant are read at their left limit,
 * the value the step integrated. */
static void pre_inputs_at(Instance *c, double time, double *t, double *xs, double *u, double *cut) {
    double H = c->t1 - c->t0, s = H > 0 ? (time - c->t0) / H : 1;
    int i;
    *t = time - 1e-9 * c->fast_step;
    slow_state_at(c, time, xs);
    inputs_at(c, time, u);
    for (i = 0; i < N_CUT; i++) cut[i] = (1 - s) * c->cut0[i] + s * c->cut1[i];
}

/* The early part at the MODEL_PRE_LANES output instants start_time + (k0 + l) output_dt, in one
 * call of the lanes function; instants past the segment's end are computed too, never used. */
MODEL_WIDE static void cache_pre(Instance *c, double k0) {
    double t[MODEL_PRE_LANES], xs[N_SLOW], u[N_INPUTS], cut[N_CUT];
    double xs_lanes[N_SLOW * MODEL_PRE_LANES], u_lanes[N_INPUTS * MODEL_PRE_LANES], cut_lanes[N_CUT * MODEL_PRE_LANES];
    const double *arg[MODEL_ARG];
    double *res[MODEL_RES];
    int l;
    for (l = 0; l < MODEL_PRE_LANES; l++) {
        c->pre_times[l] = c->start_time + (k0 + l) * c->output_dt;
        pre_inputs_at(c, c->pre_times[l], &t[l], xs, u, cut);
        to_lane(xs_lanes, MODEL_PRE_LANES, xs, N_SLOW, l);
        to_lane(u_lanes, MODEL_PRE_LANES, u, N_INPUTS, l);
        to_lane(cut_lanes, MODEL_PRE_LANES, cut, N_CUT, l);
    }
    arg[0] = t; arg[1] = xs_lanes; arg[2] = c->xf; arg[3] = u_lanes; arg[4] = c->p; arg[5] = c->pc;
    arg[6] = cut_lanes;
    res[0] = c->pre_cache;
    model_outputs_pre_lanes(arg, res);
    c->pre_cached = 1;
}

/* The early part at c->time: from the cache where gluondiag_do_steps set an output interval,
 * c->time is one of its instants and the segment holds more of them; else by itself. */
static void pre_at(Instance *c, double *pre) {
    double t, xs[N_SLOW], u[N_INPUTS], cut[N_CUT];
    const double *arg[MODEL_ARG];
    double *res[MODEL_RES];
    int l;
    if (c->output_dt > 0) {
        double k = floor((c->time - c->start_time) / c->output_dt + 0.5);
        for (l = 0; l < MODEL_PRE_LANES && c->pre_cached; l++)
            if (c->pre_times[l] == c->time) break;
        if ((!c->pre_cached || l == MODEL_PRE_LANES) && c->start_time + k * c->output_dt == c->time
            && c->t1 - c->time >= c->output_dt) {
            cache_pre(c, k);
            l = 0;
        }
        if (c->pre_cached && l < MODEL_PRE_LANES) {
            from_lane(pre, c->pre_cache, MODEL_PRE_LANES, N_PRE, l);
            return;
        }
    }
    pre_inputs_at(c, c->time, &t, xs, u, cut);
    arg[0] = &t; arg[1] = xs; arg[2] = c->xf; arg[3] = u; arg[4] = c->p; arg[5] = c->pc; arg[6] = cut;
    res[0] = pre;
    call(c, model_outputs_pre, arg, res);
}

/* Outputs at the end of the last step. */
static void compute_outputs(Instance *c) {
    double pre[N_PRE];
    const double *arg[MODEL_ARG];
    double *res[MODEL_RES];
    pre_at(c, pre);
    arg[0] = NULL; arg[1] = NULL; arg[2] = c->xf; arg[3] = NULL; arg[4] = c->p; arg[5] = c->pc;
    arg[6] = NULL; arg[7] = pre;
    res[0] = c->y;
    call(c, model_outputs, arg, res);
    c->outputs_valid = 1;
}

static const double *partial_step_matrix(Instance *c, double h, double eps) {
    int slot;
    for (slot = 0; slot < 2; slot++)
        if (fabs(c->part_h[slot] - h) <= eps) return c->PhiGamma_part[slot];
    slot = c->part_next;
    c->part_next = 1 - slot;
    step_matrix(c->A, h, c->PhiGamma_part[slot]);
    c->part_h[slot] = h;
    return c->PhiGamma_part[slot];
}

/* Fast steps end on the grid start_time + k h, computed from k rather than accumulated, so
 * that long runs keep full steps (whose matrices are precomputed) without drift. Full steps
 * that follow each other within a slow segment and before t_end go FAST_GROUP at a time. */
static fmi2Status advance(Instance *c, double t_end) {
    const double eps = 1e-6 * c->fast_step;
    double last[N_OUTPUTS];
    int i;
    if (c->group_h != c->fast_step) group_matrices(c);  /* (a restored state may have another) */
    while (c->time < t_end - eps) {
        double limit = (c->motion == 0 && !c->custom_table) ? t_end : 1e300, step_end, h, k, end;
        int m;
        if (c->time >= c->t1 - eps) PROFILED(PROFILE_SLOW, next_segment(c, limit));
        k = floor((c->time - c->start_time) / c->fast_step + 1e-6);
        end = c->t1 < t_end ? c->t1 : t_end;
        m = (int)floor((end - (c->start_time + k * c->fast_step)) / c->fast_step + 1e-6);
        if (m >= 1 && fabs(c->time - (c->start_time + k * c->fast_step)) <= eps
            && c->start_time + (k + 1) * c->fast_step > c->time) {
            if (m > FAST_GROUP) m = FAST_GROUP;
            fast_steps(c, k, m);
            step_end = c->start_time + (k + m) * c->fast_step;
            c->time = step_end > end - eps ? end : step_end;
            continue;
        }
        step_end = c->start_time + (k + 1) * c->fast_step;
        if (step_end > c->t1 - eps) step_end = c->t1;
        if (step_end > t_end - eps) step_end = t_end;
        h = step_end - c->time;
        if (!(h > 0))  /* at |t| >> fast_step, t + fast_step rounds back to t */
            return FAIL(c, "time %g s is too large for the fast step %g s to advance it", c->time, c->fast_step);
        fast_step(c, c->time, h, fabs(h - c->fast_step) <= eps ? c->PhiGamma : partial_step_matrix(c, h, eps));
        c->time = step_end;
    }
    c->time = t_end;
    memcpy(last, c->y, sizeof last);
    PROFILED(PROFILE_OUTPUTS, compute_outputs(c));
    for (i = 0; i < N_OUTPUTS; i++)
        if (!isfinite(c->y[i])) {  /* an instance in error keeps showing its last finite outputs */
            memcpy(c->y, last, sizeof last);
            return FAIL(c, "output %s is not finite at t = %g s: the simulation diverged", OUTPUT_NAMES[i], c->time);
        }
    for (i = 0; i < N_FAST; i++)
        if (!isfinite(c->xf[i])) return FAIL(c, "state diverged at t = %g s", c->time);
    return fmi2OK;
}

/* ---------------------------------------------------------------- variables */

static double *real_slot(Instance *c, fmi2ValueReference vr, int *kind) {
    if (vr < N_PARAMS && !PARAM_INTEGER[vr]) { *kind = 0; return &c->p[vr]; }
    if (vr == VR_SLOW_STEP) { *kind = 0; return &c->slow_step; }
    if (vr == VR_FAST_STEP) { *kind = 0; return &c->fast_step; }
    if (vr >= VR_INPUT0 && vr < VR_INPUT0 + N_INPUTS) { *kind = 1; return &c->u_ext[vr - VR_INPUT0]; }
    if (vr >= VR_OUTPUT0 && vr < VR_OUTPUT0 + N_OUTPUTS) { *kind = 2; return &c->y[vr - VR_OUTPUT0]; }
    return NULL;
}

static fmi2Status check_parameter(Instance *c, fmi2ValueReference vr, double value) {
    if (!isfinite(value)) return FAIL(c, "parameter %s must be finite, got %g", PARAM_NAMES[vr], value);
    if (value < PARAM_MIN[vr] || value > PARAM_MAX[vr])
        return FAIL(c, "parameter %s = %g is outside [%g, %g]", PARAM_NAMES[vr], value, PARAM_MIN[vr], PARAM_MAX[vr]);
    return fmi2OK;
}

static fmi2Status prepare(Instance *c) {
    const double *arg[MODEL_ARG];
    double *res[MODEL_RES], x0[N_SLOW + N_FAST], u[N_INPUTS];
    double ratio = c->slow_step / c->fast_step;
    int i;
    if (!(c->fast_step > 0) || !(c->slow_step > 0) || fabs(ratio - floor(ratio + 0.5)) > 1e-6 || ratio < 0.5)
        return FAIL(c, "solver steps must be positive with slow_step a multiple of fast_step, got %g and %g", c->slow_step, c->fast_step);
    if (c->motion < 0 || c->motion > N_MOTIONS)
        return FAIL(c, "motion = %d: choose 0 (inputs) or 1..%d (embedded motions)", c->motion, N_MOTIONS);
    if (c->motion > 0 && !load_table(c, c->motion))
        return FAIL(c, "cannot read resources/motion_%d.bin from '%s'", c->motion, c->resources);
    for (i = 0; i < N_PARAMS; i++)
        if (check_parameter(c, i, c->p[i]) != fmi2OK) return fmi2Error;
    c->force_cached = c->pre_cached = c->rhs_cached = 0;
    arg[0] = c->p;
    res[0] = c->pc;
    call(c, model_precompute, arg, res);
    arg[0] = c->p;
    res[0] = c->A;
    call(c, model_fast_matrix, arg, res);
    for (i = 0; i < N_FAST * N_FAST; i++)  /* (the matrix exponential would never end) */
        if (!isfinite(c->A[i])) return FAIL(c, "the structural parameters give a non-finite system matrix");
    step_matrix(c->A, c->fast_step, c->PhiGamma);
    group_matrices(c);
    c->part_h[0] = c->part_h[1] = -1;
    inputs_at(c, c->start_time, u);
    arg[0] = u; arg[1] = c->p;
    res[0] = x0;
    call(c, model_initial, arg, res);
    for (i = 0; i < N_SLOW + N_FAST; i++)
        if (!isfinite(x0[i])) return FAIL(c, "initial state is not finite (check the inputs at the start time)");
    memcpy(c->xs1, x0, sizeof c->xs1);
    memcpy(c->xf, x0 + N_SLOW, sizeof c->xf);
    c->time = c->t0 = c->t1 = c->start_time;
    slow_rhs_at(c, c->t1, c->xs1, c->d1);
    cut_at(c, c->t1, c->xs1, c->cut1);
    memcpy(c->cut0, c->cut1, sizeof c->cut0);
    compute_outputs(c);
    for (i = 0; i < N_OUTPUTS; i++)
        if (!isfinite(c->y[i])) {
            memset(c->y, 0, sizeof c->y);  /* as before initialization: never show a NaN */
            return FAIL(c, "output %s is not finite at the start time: check the parameters", OUTPUT_NAMES[i]);
        }
    return fmi2OK;
}

/* ---------------------------------------------------------------- FMI API */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    (void)n; (void)categories;
    if (!c) return fmi2Error;
    ((Instance *)c)->logging = on;
    return fmi2OK;
}

static void reset_values(Instance *c) {
    int i;
    for (i = 0; i < N_PARAMS; i++) c->p[i] = PARAM_DEFAULT[i];
    c->motion = DEFAULT_MOTION;
    c->slow_step = DEFAULT_SLOW_STEP;
    c->fast_step = DEFAULT_FAST_STEP;
    memset(c->u_ext, 0, sizeof c->u_ext);
    memset(c->y, 0, sizeof c->y);
    c->outputs_valid = 0;
    c->custom_table = 0;
    c->start_time = 0;
    c->state = ST_INSTANTIATED;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Instance *c;
    const char *path = resources ? resources : "";
    (void)visible;
    if (!cb || !cb->allocateMemory || !cb->freeMemory) return NULL;
    if (type != fmi2CoSimulation) {
        if (cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError", "only co-simulation is supported");
        return NULL;
    }
    if (!guid || strcmp(guid, MODEL_GUID) != 0) {
        if (cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError", "GUID %s does not match this binary (%s)", guid ? guid : "(null)", MODEL_GUID);
        return NULL;
    }
    c = (Instance *)cb->allocateMemory(1, sizeof(Instance));
    if (!c) return NULL;
    c->cb = *cb;
    snprintf(c->name, sizeof c->name, "%s", name ? name : "");
    c->logging = logging;
    if (strncmp(path, "file://", 7) == 0) path += 7;
    else if (strncmp(path, "file:", 5) == 0) path += 5;
    if (strncmp(path, "localhost/", 10) == 0) path += 9;
    {   /* decode %XX escapes of the URI */
        size_t i, o = 0;
        for (i = 0; path[i] && o + 1 < sizeof c->resources; i++) {
            unsigned int v;
            if (path[i] == '%' && path[i + 1] && path[i + 2] && sscanf(path + i + 1, "%2x", &v) == 1) {
                c->resources[o++] = (char)v;
                i += 2;
            } else {
                c->resources[o++] = path[i];
            }
        }
        c->resources[o] = 0;
        while (o > 0 && c->resources[o - 1] == '/') c->resources[--o] = 0;
    }
    reset_values(c);
    return c;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    int k;
    if (!inst) return;
    for (k = 0; k <= N_MOTIONS; k++) free(inst->tables[k].data);
    inst->cb.freeMemory(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDefined, fmi2Real stop) {
    Instance *inst = (Instance *)c;
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    if (!allowed(inst, "fmi2SetupExperiment", M_INST)) return fmi2Error;
    if (!isfinite(start)) return FAIL(inst, "start time must be finite");
    inst->start_time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!allowed(inst, "fmi2EnterInitializationMode", M_INST)) return fmi2Error;
    inst->state = ST_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!allowed(inst, "fmi2ExitInitializationMode", M_INIT)) return fmi2Error;
    if (prepare(inst) != fmi2OK) {
        inst->state = ST_ERROR;
        return fmi2Error;
    }
    inst->state = ST_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!allowed(inst, "fmi2Terminate", M_STEP | M_ERR)) return fmi2Error;
    inst->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return fmi2Error;
    reset_values(inst);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    int kind;
    if (!allowed(inst, "fmi2GetReal", M_INST | M_INIT | M_STEP | M_TERM | M_ERR)) return fmi2Error;
    if (n && (!vr || !value)) return FAIL(inst, "fmi2GetReal: null array");
    for (i = 0; i < n; i++) {
        double *slot = real_slot(inst, vr[i], &kind);
        if (!slot) return FAIL(inst, "fmi2GetReal: unknown value reference %u", vr[i]);
        if (kind == 2 && inst->state == ST_INIT && !inst->outputs_valid) { value[i] = 0; continue; }
        value[i] = *slot;
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!allowed(inst, "fmi2GetInteger", M_INST | M_INIT | M_STEP | M_TERM | M_ERR)) return fmi2Error;
    if (n && (!vr || !value)) return FAIL(inst, "fmi2GetInteger: null array");
    for (i = 0; i < n; i++) {
        if (vr[i] < N_PARAMS && PARAM_INTEGER[vr[i]]) value[i] = (fmi2Integer)inst->p[vr[i]];
        else if (vr[i] == VR_MOTION) value[i] = inst->motion;
        else return FAIL(inst, "fmi2GetInteger: unknown value reference %u", vr[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    (void)vr; (void)value;
    return n ? FAIL((Instance *)c, "fmi2GetBoolean: the model has no Boolean variables") : fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    (void)vr; (void)value;
    return n ? FAIL((Instance *)c, "fmi2GetString: the model has no String variables") : fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    int kind;
    if (!allowed(inst, "fmi2SetReal", M_INST | M_INIT | M_STEP)) return fmi2Error;
    if (n && (!vr || !value)) return FAIL(inst, "fmi2SetReal: null array");
    for (i = 0; i < n; i++) {
        double *slot = real_slot(inst, vr[i], &kind);
        if (!slot || kind == 2) return FAIL(inst, "fmi2SetReal: value reference %u is not settable", vr[i]);
        if (!isfinite(value[i])) return FAIL(inst, "fmi2SetReal: value of reference %u is %g (NaN or infinite)", vr[i], value[i]);
        if (kind == 0 && inst->state == ST_STEP) return FAIL(inst, "fmi2SetReal: parameters are fixed after initialization (reference %u)", vr[i]);
        if (kind == 0 && vr[i] < N_PARAMS && check_parameter(inst, vr[i], value[i]) != fmi2OK) return fmi2Error;
    }
    for (i = 0; i < n; i++) *real_slot(inst, vr[i], &kind) = value[i];
    inst->rhs_cached = 0;  /* an input may have changed */
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    if (!allowed(inst, "fmi2SetInteger", M_INST | M_INIT)) return fmi2Error;
    if (n && (!vr || !value)) return FAIL(inst, "fmi2SetInteger: null array");
    for (i = 0; i < n; i++) {
        if (vr[i] < N_PARAMS && PARAM_INTEGER[vr[i]]) {
            if (check_parameter(inst, vr[i], value[i]) != fmi2OK) return fmi2Error;
        } else if (vr[i] == VR_MOTION) {
            if (value[i] < 0 || value[i] > N_MOTIONS)
                return FAIL(inst, "motion = %d: choose 0 (inputs) or 1..%d (embedded motions)", value[i], N_MOTIONS);
        } else {
            return FAIL(inst, "fmi2SetInteger: unknown value reference %u", vr[i]);
        }
    }
    for (i = 0; i < n; i++) {
        if (vr[i] == VR_MOTION) inst->motion = value[i];
        else inst->p[vr[i]] = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    (void)vr; (void)value;
    return n ? FAIL((Instance *)c, "fmi2SetBoolean: the model has no Boolean variables") : fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    (void)vr; (void)value;
    return n ? FAIL((Instance *)c, "fmi2SetString: the model has no String variables") : fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *inst = (Instance *)c;
    if (!allowed(inst, "fmi2GetFMUstate", M_INST | M_INIT | M_STEP | M_TERM)) return fmi2Error;
    if (!state) return FAIL(inst, "fmi2GetFMUstate: null pointer");
    if (!*state) *state = inst->cb.allocateMemory(1, COPIED_BYTES);
    if (!*state) return FAIL(inst, "fmi2GetFMUstate: out of memory");
    memcpy(*state, inst, COPIED_BYTES);
    return fmi2OK;
}

/* A state to be set (perhaps deserialized from damaged bytes) must not send the instance out of
 * its arrays or into an endless loop; its other numbers at worst give non-finite outputs, which
 * the steps report. */
static int valid_state(const Instance *c, const Instance *s) {
    int i;
    if (s->state < ST_INSTANTIATED || s->state > ST_ERROR || s->motion < 0 || s->motion > N_MOTIONS) return 0;
    if (s->custom_table && !c->tables[0].data) return 0;
    if (s->state == ST_STEP && !(s->fast_step >= 1e-9 && s->slow_step >= s->fast_step && isfinite(s->slow_step))) return 0;
    if (!isfinite(s->time) || !isfinite(s->start_time) || !isfinite(s->t0) || !isfinite(s->t1)) return 0;
    for (i = 0; i < N_PARAMS; i++)
        if (!isfinite(s->p[i]) || s->p[i] < PARAM_MIN[i] || s->p[i] > PARAM_MAX[i]) return 0;
    for (i = 0; i < N_OUTPUTS; i++)
        if (!isfinite(s->y[i])) return 0;
    return 1;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Instance *inst = (Instance *)c;
    if (!allowed(inst, "fmi2SetFMUstate", M_INST | M_INIT | M_STEP | M_TERM | M_ERR)) return fmi2Error;
    if (!state) return FAIL(inst, "fmi2SetFMUstate: null state");
    if (!valid_state(inst, (const Instance *)state))
        return FAIL(inst, "fmi2SetFMUstate: the state is damaged or not of this instance (state, motion, table, steps or parameters out of range)");
    memcpy(inst, state, COPIED_BYTES);
    inst->force_cached = inst->pre_cached = inst->rhs_cached = 0;
    if (inst->motion > 0 && !load_table(inst, inst->motion)) return FAIL(inst, "cannot reload motion table");
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *inst = (Instance *)c;
    if (!inst || !state) return fmi2Error;
    if (*state) inst->cb.freeMemory(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)state;
    if (!c || !size) return fmi2Error;
    *size = COPIED_BYTES;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    if (!c || !state || size < COPIED_BYTES) return FAIL((Instance *)c, "fmi2SerializeFMUstate: buffer too small");
    memcpy(bytes, state, COPIED_BYTES);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    Instance *inst = (Instance *)c;
    if (!inst || !state || size != COPIED_BYTES) return FAIL(inst, "fmi2DeSerializeFMUstate: wrong size");
    if (!*state) *state = inst->cb.allocateMemory(1, COPIED_BYTES);
    if (!*state) return FAIL(inst, "fmi2DeSerializeFMUstate: out of memory");
    memcpy(*state, bytes, COPIED_BYTES);
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return FAIL((Instance *)c, "fmi2GetDirectionalDerivative is not provided");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return FAIL((Instance *)c, "input derivatives are not supported (canInterpolateInputs = false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)n; (void)order; (void)value;
    return FAIL((Instance *)c, "output derivatives are not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Instance *inst = (Instance *)c;
    fmi2Status status;
    (void)noSetPrior;
    if (!allowed(inst, "fmi2DoStep", M_STEP)) return fmi2Error;
    if (!(h > 0) || !isfinite(h)) return FAIL(inst, "fmi2DoStep: step size must be positive, got %g", h);
    if (fabs(t - inst->time) > 1e-9 * (1 + fabs(t)))
        return FAIL(inst, "fmi2DoStep: communication point %g s is not the current time %g s", t, inst->time);
    status = advance(inst, t + h);
    if (status != fmi2OK) inst->state = ST_ERROR;
    return status;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return FAIL((Instance *)c, "fmi2CancelStep: steps are not asynchronous");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return FAIL((Instance *)c, "fmi2GetStatus: steps are not asynchronous");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *inst = (Instance *)c;
    if (!inst || !value) return fmi2Error;
    if (s == fmi2LastSuccessfulTime) { *value = inst->time; return fmi2OK; }
    return FAIL(inst, "fmi2GetRealStatus: unsupported status kind");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return FAIL((Instance *)c, "fmi2GetIntegerStatus: unsupported status kind");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; (void)value;
    return FAIL((Instance *)c, "fmi2GetBooleanStatus: unsupported status kind");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return FAIL((Instance *)c, "fmi2GetStringStatus: unsupported status kind");
}

/* ---------------------------------------------------------------- block stepping
 * Not part of FMI: gluondiag's own driver calls this to take n communication steps of dt and
 * write the outputs after each one into out[n * N_OUTPUTS], without a round trip per sample.
 * Returns fmi2OK or fmi2Error (with the reason logged), as fmi2DoStep would. */
FMI2_Export fmi2Status gluondiag_do_steps(fmi2Component c, fmi2Real dt, int n, fmi2Real *out) {
    Instance *inst = (Instance *)c;
    int k;
    if (!allowed(inst, "gluondiag_do_steps", M_STEP)) return fmi2Error;
    if (!(dt > 0) || !isfinite(dt) || n < 0 || (n && !out))
        return FAIL(inst, "gluondiag_do_steps: need a finite dt > 0, n >= 0 and an output buffer, got dt = %g, n = %d", dt, n);
    inst->output_dt = dt;
    for (k = 0; k < n; k++) {
        fmi2Status status;
        PROFILED(PROFILE_TOTAL, status = advance(inst, inst->start_time + (floor((inst->time - inst->start_time) / dt + 0.5) + 1) * dt));
        if (status != fmi2OK) {
            inst->state = ST_ERROR;
            inst->output_dt = 0;
            return status;
        }
        memcpy(out + (size_t)k * N_OUTPUTS, inst->y, sizeof(double) * N_OUTPUTS);
    }
    inst->output_dt = 0;
    return fmi2OK;
}

/* Not part of FMI: with motion = 0, take the inputs from a table (rows x TABLE_COLS: q, qd, qdd,
 * tau_ff per joint, sampled every dt, repeating with `period`, or held at its ends if `period`
 * is 0) instead of fmi2SetReal, so that
 * gluondiag's driver runs user motions at the speed of the embedded ones. Call it before
 * fmi2ExitInitializationMode; the data are copied. */
FMI2_Export fmi2Status gluondiag_set_table(fmi2Component c, int rows, fmi2Real dt, fmi2Real period, const fmi2Real *data) {
    Instance *inst = (Instance *)c;
    size_t i, n = (size_t)rows * TABLE_COLS;
    Table *t;
    if (!allowed(inst, "gluondiag_set_table", M_INST | M_INIT)) return fmi2Error;
    if (rows < 2 || !(dt > 0) || !(period >= 0) || period > (rows - 1) * dt * (1 + 1e-9) || !data)
        return FAIL(inst, "gluondiag_set_table: need rows >= 2, dt > 0 and 0 <= period <= (rows - 1) dt");
    for (i = 0; i < n; i++)
        if (!isfinite(data[i])) return FAIL(inst, "gluondiag_set_table: entry %zu is not finite", i);
    t = &inst->tables[0];
    free(t->data);
    t->data = (double *)malloc(sizeof(double) * n);
    if (!t->data) return FAIL(inst, "gluondiag_set_table: out of memory");
    memcpy(t->data, data, sizeof(double) * n);
    t->rows = rows;
    t->dt = dt;
    t->period = period;
    inst->custom_table = 1;
    inst->rhs_cached = 0;
    return fmi2OK;
}

/* Not part of FMI: the inputs (q_ref, qd_ref, tau_ff as in the input variables) that the model
 * reads at `time`, from the motion table or the importer; for checking a table. */
FMI2_Export fmi2Status gluondiag_inputs_at(fmi2Component c, fmi2Real time, fmi2Real *u) {
    Instance *inst = (Instance *)c;
    if (!allowed(inst, "gluondiag_inputs_at", M_STEP)) return fmi2Error;
    if (!isfinite(time) || !u) return FAIL(inst, "gluondiag_inputs_at: need a finite time and a buffer");
    inputs_at(inst, time, u);
    return fmi2OK;
}
