/* The FMU core: see ocp_fmu_core.h. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "ocp_fmu_core.h"

static const char *const OCP_STATE_NAMES[] = {
    "Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode",
    "StepMode", "Terminated", "Error",
};

const char *ocp_state_name(int state) {
    for (int i = 0; i < 7; ++i)
        if (state == (1 << i)) return OCP_STATE_NAMES[i];
    return "unknown";
}

static void ocp_emit(OcpInstance *c, int status, const char *category, const char *format, va_list args) {
    char text[512];
    vsnprintf(text, sizeof text, format, args);
    if (c->log) c->log(c, status, category, text);
}

int ocp_error(OcpInstance *c, const char *format, ...) {
    va_list args;
    va_start(args, format);
    ocp_emit(c, OCP_ERROR, "logStatusError", format, args);
    va_end(args);
    c->state = OCP_ERRORED;
    return OCP_ERROR;
}

/* A state the model cannot evaluate: Discard (the standard's status for a function outside its
 * domain, so that an integrator can shorten its step); the instance stays usable. The message is
 * kept for a caller that turns it into an error (initialization). */
static int ocp_discard(OcpInstance *c, const char *format, ...) {
    va_list args;
    va_start(args, format);
    vsnprintf(c->message, sizeof c->message, format, args);
    va_end(args);
    if (c->log) c->log(c, OCP_DISCARD, "logStatusDiscard", c->message);
    return OCP_DISCARD;
}

void ocp_warning(OcpInstance *c, const char *format, ...) {
    if (!c->log_warnings) return;
    va_list args;
    va_start(args, format);
    ocp_emit(c, OCP_WARNING, "logStatusWarning", format, args);
    va_end(args);
}

void ocp_trace(OcpInstance *c, const char *format, ...) {
    if (!c->log_calls) return;
    va_list args;
    va_start(args, format);
    ocp_emit(c, OCP_OK, "logCalls", format, args);
    va_end(args);
}

int ocp_allowed(OcpInstance *c, const char *function, int states) {
    if (c->state & states) return 1;
    char allowed[256] = "";
    for (int i = 0; i < 7; ++i) {
        if (!(states & (1 << i))) continue;
        if (allowed[0]) strncat(allowed, ", ", sizeof allowed - strlen(allowed) - 1);
        strncat(allowed, OCP_STATE_NAMES[i], sizeof allowed - strlen(allowed) - 1);
    }
    ocp_error(c, "%s: illegal call sequence: the instance is in %s; allowed in %s", function,
              ocp_state_name(c->state), allowed);
    return 0;
}

void ocp_setup(OcpInstance *c, const char *name, int cosimulation, OcpLogFunction log, void *environment) {
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name ? name : "");
    c->cosimulation = cosimulation;
    c->log = log;
    c->environment = environment;
    c->log_warnings = 1;
    ocp_reset(c);
}

void ocp_reset(OcpInstance *c) {
    for (int i = 0; i < OCP_NX; ++i) c->x[i] = OCP_X_START[i];
    for (int i = 0; i < OCP_NU; ++i) c->u[i] = OCP_U_START[i];
    for (int i = 0; i < OCP_NP; ++i) c->p[i] = OCP_P_START[i];
    c->time = 0.0;
    c->stop_time_defined = 0;
    c->xdot_valid = c->y_valid = 0;
    c->state = OCP_INSTANTIATED;
}

int ocp_set_logging(OcpInstance *c, const char *function, int on, size_t n, const char *const categories[]) {
    if (n == 0) {
        c->log_calls = c->log_warnings = on ? 1 : 0;
        return OCP_OK;
    }
    for (size_t i = 0; i < n; ++i) { /* every name checked before any is applied */
        const char *name = categories[i] ? categories[i] : "";
        if (strcmp(name, "logCalls") != 0 && strcmp(name, "logStatusWarning") != 0 &&
            strcmp(name, "logStatusError") != 0 && strcmp(name, "logStatusDiscard") != 0)
            return ocp_error(c, "%s: unknown log category '%s'; allowed: logStatusError, logStatusWarning, "
                                "logStatusDiscard, logCalls",
                             function, name);
    }
    for (size_t i = 0; i < n; ++i) {
        if (strcmp(categories[i], "logCalls") == 0) c->log_calls = on ? 1 : 0;
        if (strcmp(categories[i], "logStatusWarning") == 0) c->log_warnings = on ? 1 : 0;
    } /* errors and discards are always logged */
    return OCP_OK;
}

int ocp_check_count(OcpInstance *c, const char *function, size_t n, size_t expected, const char *what) {
    if (n == expected) return OCP_OK;
    return ocp_error(c, "%s: %s has %zu elements; this model has %zu", function, what, n, expected);
}

/* ----------------------------------------------------------------------------------------------
 * evaluation */

static int ocp_all_finite(const double *v, int n) {
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static const char *ocp_first_nonfinite(const double *v, int n, const char *const *names) {
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i])) return names[i];
    return "";
}

/* The wind-axis layout's attitude rates divide by cos(theta): within the margin of theta = +/-90
 * deg the state is refused, as ocp.simulate refuses it. */
static int ocp_singular_state(const double *x) {
#if OCP_EULER_THETA >= 0
    return !(fabs(cos(x[OCP_EULER_THETA])) > OCP_EULER_MARGIN_SIN);
#else
    (void)x;
    return 0;
#endif
}

static int ocp_singular(OcpInstance *c, const double *x, double t, int discard) {
#if OCP_EULER_THETA >= 0
    double theta = x[OCP_EULER_THETA];
    int (*report)(OcpInstance *, const char *, ...) = discard ? ocp_discard : ocp_error;
    if (ocp_singular_state(x))
        return report(c, "theta = %.4g deg at t=%g s is within %g deg of the Euler-angle singularity (theta = "
                            "+/-90 deg) of the wind-axis layout, where the attitude rates are undefined; export "
                            "the quaternion layout (ocp.load_model('%s', layout='quaternion'))",
                         theta * 57.29577951308232, t, OCP_EULER_MARGIN_DEG, OCP_MODEL_NAME);
#else
    (void)x;
    (void)t;
    (void)c;
    (void)discard;
#endif
    return OCP_OK;
}

int ocp_derivatives(OcpInstance *c) {
    if (c->xdot_valid) return OCP_OK;
    for (int i = 0; i < OCP_NX; ++i)
        if (!(c->x[i] >= OCP_X_MIN[i] && c->x[i] <= OCP_X_MAX[i]))
            return ocp_discard(c, "state '%s' = %g at t=%g s is outside its range [%g, %g]", OCP_X_NAMES[i], c->x[i],
                               c->time, OCP_X_MIN[i], OCP_X_MAX[i]);
    if (ocp_singular(c, c->x, c->time, 1) != OCP_OK) return OCP_DISCARD;
    c->arg[0] = c->x;
    c->arg[1] = c->u;
    c->arg[2] = c->p;
    c->res[0] = c->xdot;
    if (OCP_DYNAMICS(c->arg, c->res, c->iw, c->w, 0) != 0)
        return ocp_error(c, "the dynamics could not be evaluated at t=%g s", c->time);
    if (!ocp_all_finite(c->xdot, OCP_NX))
        return ocp_discard(c, "the derivative of '%s' is not finite at t=%g s: the state is outside what the model "
                              "can evaluate (check the start values and inputs)",
                           ocp_first_nonfinite(c->xdot, OCP_NX, OCP_X_NAMES), c->time);
    c->xdot_valid = 1;
    return OCP_OK;
}

int ocp_outputs(OcpInstance *c) {
    if (c->y_valid) return OCP_OK;
    c->arg[0] = c->x;
    c->arg[1] = c->u;
    c->arg[2] = c->p;
    c->res[0] = c->y;
    if (OCP_OUTPUTS(c->arg, c->res, c->iw, c->w, 0) != 0)
        return ocp_error(c, "the outputs could not be evaluated at t=%g s", c->time);
    c->y_valid = 1;
    return OCP_OK;
}

/* ----------------------------------------------------------------------------------------------
 * variables by value reference */

int ocp_get_real(OcpInstance *c, const char *function, unsigned int vr, double *value) {
    int status;
    if (vr == OCP_VR_TIME) *value = c->time;
    else if (vr < OCP_VR_DX) *value = c->x[vr - OCP_VR_X];
    else if (vr < OCP_VR_U) {
        if ((status = ocp_derivatives(c)) != OCP_OK) return status;
        *value = c->xdot[vr - OCP_VR_DX];
    } else if (vr < OCP_VR_P) *value = c->u[vr - OCP_VR_U];
    else if (vr < OCP_VR_Y) *value = c->p[vr - OCP_VR_P];
    else if (vr < OCP_VR_END) {
        if ((status = ocp_outputs(c)) != OCP_OK) return status;
        *value = c->y[vr - OCP_VR_Y];
    } else
        return ocp_error(c, "%s: no variable has value reference %u (this model has 0 to %u)", function, vr,
                         (unsigned)OCP_VR_END - 1u);
    return OCP_OK;
}

static int ocp_check_range(OcpInstance *c, const char *function, const char *kind, const char *name, double value,
                           double lower, double upper) {
    if (!isfinite(value))
        return ocp_error(c, "%s: %s '%s' must be a finite number, got %g", function, kind, name, value);
    if (value < lower || value > upper)
        return ocp_error(c, "%s: %s '%s' = %.10g is outside its range [%.10g, %.10g]", function, kind, name, value,
                         lower, upper);
    return OCP_OK;
}

int ocp_set_real(OcpInstance *c, const char *function, unsigned int vr, double value) {
    const int before_run = OCP_INSTANTIATED | OCP_INITIALIZATION;
    int i, status;
    if (vr >= OCP_VR_X && vr < OCP_VR_DX) {
        i = (int)(vr - OCP_VR_X);
        if (!ocp_allowed(c, function, before_run)) return OCP_ERROR;
        status = ocp_check_range(c, function, "state", OCP_X_NAMES[i], value, OCP_X_MIN[i], OCP_X_MAX[i]);
        if (status != OCP_OK) return status;
        c->x[i] = value;
    } else if (vr >= OCP_VR_U && vr < OCP_VR_P) {
        i = (int)(vr - OCP_VR_U);
        if (!ocp_allowed(c, function, before_run | OCP_EVENT | OCP_CONTINUOUS | OCP_STEP_COMPLETE)) return OCP_ERROR;
        status = ocp_check_range(c, function, "input", OCP_U_NAMES[i], value, OCP_U_MIN[i], OCP_U_MAX[i]);
        if (status != OCP_OK) return status;
        c->u[i] = value;
    } else if (vr >= OCP_VR_P && vr < OCP_VR_Y) {
        i = (int)(vr - OCP_VR_P);
        if (!ocp_allowed(c, function, before_run)) return OCP_ERROR;
        status = ocp_check_range(c, function, "parameter", OCP_P_NAMES[i], value, OCP_P_MIN[i], OCP_P_MAX[i]);
        if (status != OCP_OK) return status;
        c->p[i] = value;
    } else if (vr < OCP_VR_END) {
        return ocp_error(c, "%s: value reference %u is %s, which cannot be set", function, vr,
                         vr == OCP_VR_TIME ? "the time" : vr < OCP_VR_U ? "a state derivative" : "an output");
    } else {
        return ocp_error(c, "%s: no variable has value reference %u (this model has 0 to %u)", function, vr,
                         (unsigned)OCP_VR_END - 1u);
    }
    c->xdot_valid = c->y_valid = 0;
    return OCP_OK;
}

int ocp_get_vector(OcpInstance *c, const char *function, int which, double *out, size_t n) {
    static const char *const what[] = {"the state vector", "the derivative vector", "the nominal vector"};
    if (ocp_check_count(c, function, n, OCP_NX, what[which]) != OCP_OK) return OCP_ERROR;
    if (n > 0 && out == NULL) return ocp_error(c, "%s: the output array is NULL", function);
    if (which == OCP_DERIVATIVES) {
        int status = ocp_derivatives(c);
        if (status != OCP_OK) return status;
    }
    const double *source = which == OCP_STATES ? c->x : which == OCP_DERIVATIVES ? c->xdot : OCP_X_NOMINAL;
    for (size_t i = 0; i < n; ++i) out[i] = source[i];
    return OCP_OK;
}

int ocp_set_states(OcpInstance *c, const char *function, const double *x, size_t n) {
    if (!ocp_allowed(c, function, OCP_EVENT | OCP_CONTINUOUS)) return OCP_ERROR;
    if (ocp_check_count(c, function, n, OCP_NX, "the state vector") != OCP_OK) return OCP_ERROR;
    for (int i = 0; i < OCP_NX; ++i)
        if (!isfinite(x[i]))
            return ocp_error(c, "%s: state '%s' is not finite (%g) at t=%g s", function, OCP_X_NAMES[i], x[i],
                             c->time);
    for (int i = 0; i < OCP_NX; ++i) c->x[i] = x[i];
    c->xdot_valid = c->y_valid = 0;
    return OCP_OK;
}

int ocp_set_time(OcpInstance *c, const char *function, double time) {
    if (!ocp_allowed(c, function, OCP_EVENT | OCP_CONTINUOUS)) return OCP_ERROR;
    if (!isfinite(time)) return ocp_error(c, "%s: the time must be finite, got %g", function, time);
    c->time = time; /* the dynamics are autonomous: outputs and derivatives stay valid */
    return OCP_OK;
}

/* ----------------------------------------------------------------------------------------------
 * initialization and the co-simulation step */

int ocp_enter_initialization(OcpInstance *c, const char *function) {
    if (!ocp_allowed(c, function, OCP_INSTANTIATED)) return OCP_ERROR;
    c->state = OCP_INITIALIZATION;
    return OCP_OK;
}

int ocp_exit_initialization(OcpInstance *c, const char *function) {
    if (!ocp_allowed(c, function, OCP_INITIALIZATION)) return OCP_ERROR;
    int status = ocp_derivatives(c);
    if (status == OCP_DISCARD) return ocp_error(c, "%s: the start values: %s", function, c->message);
    if (status != OCP_OK || ocp_outputs(c) != OCP_OK) return OCP_ERROR;
    c->state = c->cosimulation ? OCP_STEP_COMPLETE : OCP_EVENT;
    return OCP_OK;
}

int ocp_do_step(OcpInstance *c, const char *function, double t, double h) {
    if (!ocp_allowed(c, function, OCP_STEP_COMPLETE)) return OCP_ERROR;
    if (!isfinite(t) || !isfinite(h) || h <= 0.0 || !isfinite(t + h))
        return ocp_error(c, "%s: the communication step must be positive and finite, got %g s at t=%g s", function,
                         h, t);
    if (fabs(t - c->time) > 1e-9 * (1.0 + fabs(c->time)) + 1e-6 * (h < OCP_DT ? h : OCP_DT))
        return ocp_error(c, "%s: the communication point %.12g s is not the instance's time %.12g s", function, t,
                         c->time);
    if (c->stop_time_defined && t + h > c->stop_time * (1.0 + 1e-12) + 1e-12)
        return ocp_error(c, "%s: the step to %.12g s passes the stop time %.12g s given at setup", function, t + h,
                         c->stop_time);
    double full = floor(h / OCP_DT + 1e-9);
    if (full > OCP_MAX_SUBSTEPS)
        return ocp_error(c, "%s: a communication step of %g s is %.3g RK4 steps of %g s; at most %g per call: "
                            "give a shorter communication step",
                         function, h, full, OCP_DT, (double)OCP_MAX_SUBSTEPS);
    long steps = (long)full;
    double rest = h - full * OCP_DT;
    if (steps > 0 && rest <= 1e-9 * OCP_DT) rest = 0.0; /* round-off of a whole number of steps */
    if (steps == 0) rest = h;
    double start[OCP_DIM(OCP_NX)], xnext[OCP_DIM(OCP_NX)];
    for (int i = 0; i < OCP_NX; ++i) start[i] = c->x[i];
    for (long k = 0; k <= steps; ++k) {
        double dt = k < steps ? OCP_DT : rest;
        if (dt <= 0.0) continue;
        c->arg[0] = c->x;
        c->arg[1] = c->u;
        c->arg[2] = c->p;
        c->arg[3] = &dt;
        c->res[0] = xnext;
        int failed = OCP_RK4_STEP(c->arg, c->res, c->iw, c->w, 0) != 0 || !ocp_all_finite(xnext, OCP_NX);
        if (failed || ocp_singular_state(xnext)) {
            for (int i = 0; i < OCP_NX; ++i) c->x[i] = start[i]; /* the instance stays at t */
            c->xdot_valid = c->y_valid = 0;
            if (failed)
                return ocp_error(c, "%s: the state is not finite after an RK4 step of %g s at t=%.12g s (the "
                                    "inputs or the start values leave what the model can evaluate); the instance "
                                    "stays at t=%.12g s",
                                 function, dt, t + (double)k * OCP_DT, t);
            ocp_singular(c, xnext, t + (double)k * OCP_DT + dt, 0);
            return OCP_ERROR;
        }
        for (int i = 0; i < OCP_NX; ++i) c->x[i] = xnext[i];
    }
    c->time = t + h;
    c->xdot_valid = c->y_valid = 0;
    return OCP_OK;
}
