/* A room whose FMU says fmi2Fatal once past t_fatal, and aborts if it is
 * called at all after that (the standard allows no call after fmi2Fatal,
 * not even fmi2FreeInstance): an importer that obeys exits cleanly. */
#include <stdlib.h>
enum { T, DER_T, T_FATAL, FATAL, N_REALS };
#define N_STATES 1
#define N_INDICATORS 0
static const int STATE_VR[N_STATES] = {T};
static const int DERIV_VR[N_STATES] = {DER_T};
#define ON_CALL(m) do { if ((m)->r[FATAL] != 0.0) abort(); } while (0)
#define MODEL_FATAL(m) ((m)->t > (m)->r[T_FATAL] ? ((m)->r[FATAL] = 1.0, 1) : 0)
#include "model.h"

static void model_start(double *r) { r[T] = 20.0; r[DER_T] = 0.0; r[T_FATAL] = 50.0; r[FATAL] = 0.0; }
static void model_derivatives(double t, double *r) { (void)t; r[DER_T] = -r[T] / 1000.0; }
static void model_indicators(double t, const double *r, double *z) { (void)t; (void)r; (void)z; }
static double model_event(double t, double *r) { (void)t; (void)r; return -1.0; }
static int model_step_event(double t, const double *r) { (void)t; (void)r; return 0; }
