/*
 * Probe3: the Probe test FMU (probe.c) as an FMI 3.0 Co-Simulation FMU, for the master's
 * FMI 3.0 import.
 *
 * Every output is a function of the inputs and of the FMU's time:
 *   y_c = u_c, y_d = u_d, i_out = i_in (Int32), j_out = j_in (Int64), e_out = e_in
 *   (Enumeration, accessed as Int64), b_out = b_in, s_out = s_in, t = time,
 *   counter = floor(time), odd = counter is odd, label = "n=<counter>", steps = the number of
 *   fmi3DoStep calls that returned OK (Int64).
 * When a step reaches `end_time`, `end_mode` decides:
 *   0  the FMU ends the simulation: fmi3OK with terminateSimulation = true, the time set to
 *      end_time (= lastSuccessfulTime);
 *   1  the step is discarded: fmi3Discard, terminateSimulation = false, the time unchanged;
 *   2  an early return (only if the importer allowed it): fmi3OK with earlyReturn = true and
 *      lastSuccessfulTime = end_time, the time set to end_time; later steps run normally.
 * doStep checks the communication point against its time, a positive step size and the stop
 * time of fmi3EnterInitializationMode (a step past it is an fmi3Error).
 *
 * Only the functions the master binds are exported (it resolves the rest optionally). The
 * FMI 3.0 C types are declared here, as the standard's headers give them, so the file builds
 * with nothing but a C compiler.
 */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef uint32_t fmi3ValueReference;
typedef double fmi3Float64;
typedef int32_t fmi3Int32;
typedef int64_t fmi3Int64;
typedef bool fmi3Boolean;
typedef const char *fmi3String;

typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String,
                                       fmi3String);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean *, fmi3Float64 *);

#define EXPORT __attribute__((visibility("default")))
#define TOKEN "{5b1d0c52-7f3e-4e8a-9c61-0d2f8a4b7e93}"
#define TEXT 256

enum {
    VR_TIME, VR_T, VR_U_C, VR_U_D, VR_I_IN, VR_J_IN, VR_E_IN, VR_B_IN, VR_S_IN, VR_Y_C, VR_Y_D,
    VR_I_OUT, VR_J_OUT, VR_E_OUT, VR_B_OUT, VR_S_OUT, VR_COUNTER, VR_ODD, VR_LABEL, VR_STEPS,
    VR_END_TIME, VR_END_MODE
};

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    double time, stop, end_time, u_c, u_d;
    int32_t i_in, end_mode;
    int64_t j_in, e_in, steps;
    bool stop_defined, b_in, early_allowed, early_done, terminated, failed;
    char s_in[TEXT], label[TEXT];
} Probe;

__attribute__((format(printf, 3, 4))) static void say(Probe *p, fmi3Status status, const char *fmt, ...) {
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (p->log) p->log(p->env, status, "logStatusError", msg);
}

static void copy_text(char *to, const char *from) {
    strncpy(to, from ? from : "", TEXT - 1);
    to[TEXT - 1] = '\0';
}

static int32_t counter(const Probe *p) { return (int32_t)floor(p->time + 1e-9); }

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
    fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_allowed,
    const fmi3ValueReference required[], size_t n_required, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    (void)name;
    (void)resources;
    (void)visible;
    (void)logging;
    (void)required;
    (void)update;
    if (!token || strcmp(token, TOKEN) != 0 || event_mode || n_required != 0) return NULL;
    Probe *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->env = env;
    p->log = log;
    p->end_time = 1e300;
    p->early_allowed = early_allowed;
    return p;
}

EXPORT void fmi3FreeInstance(fmi3Instance c) { free(c); }

EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n,
                                      const fmi3String cats[]) {
    (void)c;
    (void)on;
    (void)n;
    (void)cats;
    return fmi3OK;
}

EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined,
                                              fmi3Float64 tol, fmi3Float64 start,
                                              fmi3Boolean stop_defined, fmi3Float64 stop) {
    Probe *p = c;
    (void)tol_defined;
    (void)tol;
    p->time = start;
    p->stop_defined = stop_defined;
    p->stop = stop;
    return fmi3OK;
}

EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { (void)c; return fmi3OK; }
EXPORT fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }
EXPORT fmi3Status fmi3Reset(fmi3Instance c) { (void)c; return fmi3Error; }

static fmi3Status unknown(Probe *p, const char *what, fmi3ValueReference vr) {
    say(p, fmi3Error, "%s: no variable with value reference %u", what, vr);
    return fmi3Error;
}

#define CHECK_SIZES(what)                                                                  \
    if (nv != n) {                                                                         \
        say(p, fmi3Error, "%s: %zu values for %zu value references", what, nv, n);         \
        return fmi3Error;                                                                  \
    }

EXPORT fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                 fmi3Float64 v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3GetFloat64");
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_TIME: case VR_T: v[i] = p->time; break;
        case VR_U_C: case VR_Y_C: v[i] = p->u_c; break;
        case VR_U_D: case VR_Y_D: v[i] = p->u_d; break;
        case VR_END_TIME: v[i] = p->end_time; break;
        default: return unknown(p, "fmi3GetFloat64", vr[i]);
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                               fmi3Int32 v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3GetInt32");
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_I_IN: case VR_I_OUT: v[i] = p->i_in; break;
        case VR_COUNTER: v[i] = counter(p); break;
        case VR_END_MODE: v[i] = p->end_mode; break;
        default: return unknown(p, "fmi3GetInt32", vr[i]);
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                               fmi3Int64 v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3GetInt64");
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_J_IN: case VR_J_OUT: v[i] = p->j_in; break;
        case VR_E_IN: case VR_E_OUT: v[i] = p->e_in; break;
        case VR_STEPS: v[i] = p->steps; break;
        default: return unknown(p, "fmi3GetInt64", vr[i]);
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                 fmi3Boolean v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3GetBoolean");
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_B_IN: case VR_B_OUT: v[i] = p->b_in; break;
        case VR_ODD: v[i] = counter(p) % 2 != 0; break;
        default: return unknown(p, "fmi3GetBoolean", vr[i]);
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                fmi3String v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3GetString");
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_S_IN: case VR_S_OUT: v[i] = p->s_in; break;
        case VR_LABEL:
            snprintf(p->label, TEXT, "n=%d", counter(p));
            v[i] = p->label;
            break;
        default: return unknown(p, "fmi3GetString", vr[i]);
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                 const fmi3Float64 v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3SetFloat64");
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_U_C: p->u_c = v[i]; break;
        case VR_U_D: p->u_d = v[i]; break;
        case VR_END_TIME: p->end_time = v[i]; break;
        default: return unknown(p, "fmi3SetFloat64", vr[i]);
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                               const fmi3Int32 v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3SetInt32");
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_I_IN: p->i_in = v[i]; break;
        case VR_END_MODE: p->end_mode = v[i]; break;
        default: return unknown(p, "fmi3SetInt32", vr[i]);
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                               const fmi3Int64 v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3SetInt64");
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_J_IN: p->j_in = v[i]; break;
        case VR_E_IN: p->e_in = v[i]; break;
        default: return unknown(p, "fmi3SetInt64", vr[i]);
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                 const fmi3Boolean v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3SetBoolean");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_B_IN) return unknown(p, "fmi3SetBoolean", vr[i]);
        p->b_in = v[i];
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                                const fmi3String v[], size_t nv) {
    Probe *p = c;
    CHECK_SIZES("fmi3SetString");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_S_IN) return unknown(p, "fmi3SetString", vr[i]);
        copy_text(p->s_in, v[i]);
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h,
                             fmi3Boolean no_prior, fmi3Boolean *event_needed,
                             fmi3Boolean *terminate, fmi3Boolean *early,
                             fmi3Float64 *last_successful) {
    Probe *p = c;
    (void)no_prior;
    double tol = 1e-9 * fmax(1.0, fabs(t));
    *event_needed = false;
    *terminate = false;
    *early = false;
    *last_successful = p->time;
    if (p->terminated || p->failed) {
        say(p, fmi3Error, "fmi3DoStep after the simulation ended");
        return fmi3Error;
    }
    if (!(h > 0.0)) {
        say(p, fmi3Error, "fmi3DoStep: step size %g is not positive", h);
        return fmi3Error;
    }
    if (fabs(t - p->time) > tol) {
        say(p, fmi3Error, "fmi3DoStep: communication point %.17g is not the time %.17g", t,
            p->time);
        return fmi3Error;
    }
    if (p->stop_defined && t + h > p->stop + 1e-9 * fmax(1.0, fabs(p->stop))) {
        say(p, fmi3Error, "fmi3DoStep: t + h = %.17g is past the stop time %.17g", t + h,
            p->stop);
        return fmi3Error;
    }
    bool reaches_end = t + h >= p->end_time - tol;
    if (reaches_end && p->end_mode == 0) {
        p->time = p->end_time;
        p->terminated = true;
        p->steps++;
        *terminate = true;
        *last_successful = p->time;
        say(p, fmi3OK, "the simulation ends at t = %g", p->end_time);
        return fmi3OK;
    }
    if (reaches_end && p->end_mode == 1) {
        p->failed = true;
        say(p, fmi3Discard, "cannot step past t = %g", p->end_time);
        return fmi3Discard;
    }
    if (reaches_end && p->end_mode == 2 && p->early_allowed && !p->early_done &&
        p->end_time > t + tol && p->end_time < t + h - tol) {
        p->time = p->end_time;
        p->early_done = true;
        p->steps++;
        *early = true;
        *last_successful = p->time;
        return fmi3OK;
    }
    p->time = t + h;
    p->steps++;
    *last_successful = p->time;
    return fmi3OK;
}
