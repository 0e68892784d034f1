/* The bench's own glue to DAQP (feature `daqp`): one workspace, set up
 * once for box-constrained QPs of one size, then updated in place per QP
 * (H, f, bounds and the warm working set), as an online user of DAQP would
 * run it. DAQP's own sources are not in this repository: the build compiles
 * them from DAQP_SRC (see bench/build.rs). */
#include "api.h"
#include <string.h>

static DAQPWorkspace work;
static DAQPProblem problem;
static DAQPSettings settings;

/* Set up for min ½xᵀHx + fᵀx s.t. lower ≤ x ≤ upper with n variables
 * (H row-major, n×n; sense: 0 free, DAQP_ACTIVE | DAQP_LOWER at a lower
 * bound, DAQP_ACTIVE at an upper one). The buffers must outlive every
 * later solve: DAQP keeps the pointers. primal_tol ≤ 0 keeps the default. */
int cdpr_daqp_setup(int n, double *hessian, double *linear, double *lower,
                    double *upper, int *sense, double primal_tol) {
    /* A later set-up (each contender's) frees the last one's memory first,
     * as daqp_quadprog does: the settings are ours (static), not DAQP's. */
    if (work.sense != NULL) {
        work.settings = NULL;
        free_daqp_workspace(&work);
        free_daqp_ldp(&work);
    }
    memset(&work, 0, sizeof work);
    memset(&problem, 0, sizeof problem);
    daqp_default_settings(&settings);
    if (primal_tol > 0) {
        settings.primal_tol = primal_tol;
    }
    work.settings = &settings;
    problem.n = n;
    problem.m = n;
    problem.ms = n;
    problem.H = hessian;
    problem.f = linear;
    problem.A = NULL;
    problem.bupper = upper;
    problem.blower = lower;
    problem.sense = sense;
    problem.break_points = NULL;
    problem.nh = 0;
    problem.problem_type = 0;
    return setup_daqp(&problem, &work, NULL);
}

/* Solve the QP now in the set-up buffers, from the working set in `sense`:
 * the whole per-QP cost (H's factor and inverse, then the iterations).
 * Returns DAQP's exit flag (1 optimal). */
int cdpr_daqp_solve(double *x, int *iterations) {
    const int mask = DAQP_UPDATE_Rinv | DAQP_UPDATE_M | DAQP_UPDATE_v |
                     DAQP_UPDATE_d | DAQP_UPDATE_sense |
                     DAQP_UPDATE_unconstrained;
    DAQPResult result;
    memset(&result, 0, sizeof result);
    result.x = x;
    result.lam = NULL;
    int flag = daqp_update_ldp(mask, &work, &problem);
    if (flag < 0) {
        return flag;
    }
    daqp_solve(&result, &work);
    *iterations = result.iter;
    return result.exitflag;
}
