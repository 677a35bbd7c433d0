/* A room that cools, and an FMU that never returns from a step once the
 * time passes t_crash: what fsid must not leave running when it is
 * interrupted or killed. */
enum { T, DER_T, T_CRASH, N_REALS };
#define N_STATES 1
#define N_INDICATORS 0
static const int STATE_VR[N_STATES] = {T};
static const int DERIV_VR[N_STATES] = {DER_T};
#include "model.h"

static void model_start(double *r) {
    r[T] = 20.0; r[DER_T] = 0.0; r[T_CRASH] = 100.0;
}

static void model_derivatives(double t, double *r) {
    volatile int forever = 1;
    while (t > r[T_CRASH] && forever) {
    }
    r[DER_T] = -r[T] / 1000.0;
}

static void model_indicators(double t, const double *r, double *z) { (void)t; (void)r; (void)z; }
static double model_event(double t, double *r) { (void)t; (void)r; return -1.0; }
static int model_step_event(double t, const double *r) { (void)t; (void)r; return 0; }
