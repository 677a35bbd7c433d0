/* A wall of N_NODES layers between a room at T_in and the outside at
 * T_out, model exchange: a stiff linear system (the thin surface layers
 * answer in seconds, the wall in days), for the integrator at the scale of
 * a building model. Value references: the node temperatures 0..N-1, their
 * derivatives N..2N-1, then T_in, T_out. */
#define N_NODES 200
enum { T_IN = 2 * N_NODES, T_OUT, N_REALS };
#define N_STATES N_NODES
#define N_INDICATORS 0
static int STATE_VR[N_STATES];
static int DERIV_VR[N_STATES];
#include "model.h"

/* 0.3 m of concrete: layer capacity and conductance, surface films 8 and 25 W/m2K. */
static const double C_LAYER = 2.0e6 * 0.3 / N_NODES, G_LAYER = 1.8 / (0.3 / N_NODES), H_IN = 8.0, H_OUT = 25.0;

static void model_start(double *r) {
    for (int i = 0; i < N_NODES; i++) { STATE_VR[i] = i; DERIV_VR[i] = N_NODES + i; r[i] = 15.0; }
    r[T_IN] = 20.0; r[T_OUT] = 0.0;
}

static void model_derivatives(double t, double *r) {
    (void)t;
    for (int i = 0; i < N_NODES; i++) {
        double left = i == 0 ? H_IN * (r[T_IN] - r[0]) : G_LAYER * (r[i - 1] - r[i]);
        double right = i == N_NODES - 1 ? H_OUT * (r[T_OUT] - r[i]) : G_LAYER * (r[i + 1] - r[i]);
        r[N_NODES + i] = (left + right) / C_LAYER;
    }
}

static void model_indicators(double t, const double *r, double *z) { (void)t; (void)r; (void)z; }
static double model_event(double t, double *r) { (void)t; (void)r; return -1.0; }
static int model_step_event(double t, const double *r) { (void)t; (void)r; return 0; }
