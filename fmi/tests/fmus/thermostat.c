/* One room (R, C) on a thermostat with hysteresis, under an outside
 * temperature that steps at t_step: state events (the thermostat), a time
 * event (the step) and one step event (asked after t_step_event). Its
 * trajectory is a chain of exponentials, which the test knows exactly. */
enum { T, DER_T, Q, ON, TA, R, C, P, T_LOW, T_HIGH, TA0, TA1, T_STEP, N_STEP_EVENTS, T_STEP_EVENT, ASKED, N_REALS };
#define N_STATES 1
#define N_INDICATORS 2
static const int STATE_VR[N_STATES] = {T};
static const int DERIV_VR[N_STATES] = {DER_T};
#include "model.h"

static void model_start(double *r) {
    memset(r, 0, N_REALS * sizeof(double));
    r[T] = 21.0; r[R] = 0.01; r[C] = 1e6; r[P] = 2500.0; r[T_LOW] = 20.0; r[T_HIGH] = 22.0;
    r[TA0] = 5.0; r[TA1] = 0.0; r[T_STEP] = 5000.0; r[T_STEP_EVENT] = 3000.0; r[TA] = r[TA0];
}

static void model_derivatives(double t, double *r) {
    (void)t;
    r[Q] = r[P] * r[ON];
    r[DER_T] = ((r[TA] - r[T]) / r[R] + r[Q]) / r[C];
}

static void model_indicators(double t, const double *r, double *z) {
    (void)t;
    z[0] = r[T] - r[T_LOW];
    z[1] = r[T] - r[T_HIGH];
}

static double model_event(double t, double *r) {
    r[TA] = t >= r[T_STEP] ? r[TA1] : r[TA0];
    if (r[T] <= r[T_LOW]) r[ON] = 1.0;
    if (r[T] > r[T_HIGH]) r[ON] = 0.0;
    if (r[ASKED] == 1.0) { r[N_STEP_EVENTS] += 1.0; r[ASKED] = 2.0; }
    return t < r[T_STEP] ? r[T_STEP] : -1.0;
}

static int model_step_event(double t, const double *r) {
    if (t >= r[T_STEP_EVENT] && r[ASKED] == 0.0) {
        ((double *)r)[ASKED] = 1.0;
        return 1;
    }
    return 0;
}
