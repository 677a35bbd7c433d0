/* A room that cools, and an FMU whose code recurses without end once the
 * time passes t_crash: a stack overflow in a step, as a buggy exporter's
 * recursive equation solver can have. */
enum { T, DER_T, T_CRASH, N_REALS };
#define N_STATES 1
#define N_INDICATORS 0
static const int STATE_VR[N_STATES] = {T};
static const int DERIV_VR[N_STATES] = {DER_T};
#include "model.h"

static void model_start(double *r) {
    r[T] = 20.0; r[DER_T] = 0.0; r[T_CRASH] = 100.0;
}

/* Not a tail call (the sum after it), so no compiler turns it into a loop. */
static double deeper(double x) {
    volatile char frame[256]; /* under a page: each call touches the next page, so the overflow meets the guard page, never skips it */
    frame[0] = (char)x;
    return deeper(x + 1.0) + frame[0];
}

static void model_derivatives(double t, double *r) {
    if (t > r[T_CRASH]) {
        r[DER_T] = deeper(t);
    }
    r[DER_T] = -r[T] / 1000.0;
}

static void model_indicators(double t, const double *r, double *z) { (void)t; (void)r; (void)z; }
static double model_event(double t, double *r) { (void)t; (void)r; return -1.0; }
static int model_step_event(double t, const double *r) { (void)t; (void)r; return 0; }
