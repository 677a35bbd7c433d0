/* One room, model exchange, with a heat input: C dT/dt = (Ta - T)/R + Q.
 * No events: what a plant needs, an input and an output. */
enum { T, DER_T, Q, TA, R, C, N_REALS };
#define N_STATES 1
#define N_INDICATORS 0
static const int STATE_VR[N_STATES] = {T};
static const int DERIV_VR[N_STATES] = {DER_T};
#include "model.h"

static void model_start(double *r) {
    r[T] = 293.15; r[DER_T] = 0.0; r[Q] = 0.0; r[TA] = 278.15; r[R] = 0.01; r[C] = 1e6;
}

static void model_derivatives(double t, double *r) {
    (void)t;
    r[DER_T] = ((r[TA] - r[T]) / r[R] + r[Q]) / r[C];
}

static void model_indicators(double t, const double *r, double *z) { (void)t; (void)r; (void)z; }
static double model_event(double t, double *r) { (void)t; (void)r; return -1.0; }
static int model_step_event(double t, const double *r) { (void)t; (void)r; return 0; }
