/* A room heated by a fan coil that runs while its input `u` is above 0.5.
 * As in a Modelica tool's export, the relation u > 0.5 changes only at an
 * event (its indicator is u - 0.5): the derivative depends discontinuously
 * on an input, so an importer that sets a new u without an event never
 * switches the fan. With `steady` = 1 the room starts at its steady state
 * for the inputs set in initialization mode (an initial equation). Its
 * output Ta_out is the outdoor air it was given. */
enum { T, DER_T, U, TA, ON, R, C, P, STEADY, TA_OUT, N_REALS };
#define N_STATES 1
#define N_INDICATORS 1
static const int STATE_VR[N_STATES] = {T};
static const int DERIV_VR[N_STATES] = {DER_T};
#define MODEL_INIT(r) model_init(r)
static void model_init(double *r);
#include "model.h"

static void model_start(double *r) {
    memset(r, 0, N_REALS * sizeof(double));
    r[T] = 15.0; r[TA] = 5.0; r[R] = 0.01; r[C] = 1e6; r[P] = 2000.0;
}

static void model_init(double *r) {
    r[ON] = r[U] > 0.5;
    if (r[STEADY] != 0.0) r[T] = r[TA] + r[R] * r[P] * r[ON];
}

static void model_derivatives(double t, double *r) {
    (void)t;
    r[DER_T] = ((r[TA] - r[T]) / r[R] + r[P] * r[ON]) / r[C];
    r[TA_OUT] = r[TA];
}

static void model_indicators(double t, const double *r, double *z) { (void)t; z[0] = r[U] - 0.5; }
static double model_event(double t, double *r) { (void)t; r[ON] = r[U] > 0.5; return -1.0; }
static int model_step_event(double t, const double *r) { (void)t; (void)r; return 0; }
