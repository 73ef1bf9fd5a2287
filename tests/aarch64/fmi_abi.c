/*
 * fmi_abi: drives an FMU binary through its C interface the way a C master does, and prints
 * what it reads back in a form two machines can compare byte for byte (Reals as C99 hex
 * floats, exact). tests/aarch64/run.sh builds it for x86-64 and for aarch64 and compares the
 * two runs on the same FMU.
 *
 * Usage: fmi_abi LIBRARY GUID RESOURCE_URI INPUTS OUTPUTS COMMAND [ARGS]
 *   INPUTS   Real inputs set before initialisation and before every step: "vr=value,..."
 *   OUTPUTS  Real outputs read after the steps: "vr,vr,..."
 *   many N CYCLES STEPS   CYCLES times: N instances alive at once (instance k's inputs scaled
 *                         by 1 + k/1000), stepped round-robin STEPS steps of 1 ms, outputs of
 *                         every instance printed, then all freed
 *   log                   instances with loggingOn: an unknown value reference; logging
 *                         turned off, then a negative step (errors are logged regardless);
 *                         logging off at instantiation, then logAll and 100 steps (events);
 *                         every message the FMU sends to the (variadic) logger is printed
 *                         with the environment it came back with
 *   save FILE N M         N steps, fmi2GetFMUstate, serialized into FILE; M steps more;
 *                         outputs printed; then the state is restored in the same instance
 *                         and the M steps repeated (the same outputs again)
 *   load FILE N M         the state of FILE (written by `save ... N ...`, on any machine)
 *                         deserialized into a fresh initialised instance, then M steps;
 *                         outputs printed: the same lines as `save` prints
 * Exit status 1 on any call that does not return the expected status, with a message on stderr.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef char fmi2Byte;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;

typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define STEP 1e-3
#define MAX_VARS 64

static struct {
    fmi2Component (*instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    void (*free_instance)(fmi2Component);
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*enter_init)(fmi2Component);
    fmi2Status (*exit_init)(fmi2Component);
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
    fmi2Status (*do_step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*set_debug_logging)(fmi2Component, fmi2Boolean, size_t, const fmi2String *);
    fmi2Status (*get_state)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*set_state)(fmi2Component, fmi2FMUstate);
    fmi2Status (*free_state)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*state_size)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*serialize)(fmi2Component, fmi2FMUstate, fmi2Byte *, size_t);
    fmi2Status (*deserialize)(fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *);
} fmi;

static const char *guid, *resources;
static fmi2ValueReference in_vr[MAX_VARS], out_vr[MAX_VARS];
static fmi2Real in_value[MAX_VARS];
static size_t n_in, n_out;

static void fail(const char *what) {
    fprintf(stderr, "fmi_abi: %s\n", what);
    exit(1);
}

static void expect(fmi2Status got, fmi2Status wanted, const char *call) {
    if (got != wanted) {
        fprintf(stderr, "fmi_abi: %s returned %d, expected %d\n", call, got, wanted);
        exit(1);
    }
}

static void *symbol(void *library, const char *name) {
    void *f = dlsym(library, name);
    if (!f) {
        fprintf(stderr, "fmi_abi: no %s: %s\n", name, dlerror());
        exit(1);
    }
    return f;
}

/* The environment handed to every instance: which instance a logged message belongs to. */
typedef struct {
    int index;
} Environment;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String format, ...) {
    char message[1024];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    printf("log env=%d instance=%s status=%d category=%s: %s\n",
           env ? ((Environment *)env)->index : -1, name, status, category, message);
}

static fmi2Component instantiate(const char *name, Environment *env, int logging) {
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, env};
    fmi2Component c = fmi.instantiate(name, fmi2CoSimulation, guid, resources, &callbacks, 0,
                                      logging);
    if (!c) fail("fmi2Instantiate returned NULL");
    return c;
}

static void set_inputs(fmi2Component c, double scale) {
    fmi2Real v[MAX_VARS];
    for (size_t i = 0; i < n_in; i++) v[i] = in_value[i] * scale;
    expect(fmi.set_real(c, in_vr, n_in, v), fmi2OK, "fmi2SetReal");
}

static void initialise(fmi2Component c, double scale) {
    expect(fmi.setup(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK, "fmi2SetupExperiment");
    set_inputs(c, scale);
    expect(fmi.enter_init(c), fmi2OK, "fmi2EnterInitializationMode");
    expect(fmi.exit_init(c), fmi2OK, "fmi2ExitInitializationMode");
}

static void step(fmi2Component c, int n, double scale) {
    set_inputs(c, scale);
    expect(fmi.do_step(c, n * STEP, STEP, 1), fmi2OK, "fmi2DoStep");
}

static void print_outputs(const char *label, fmi2Component c) {
    fmi2Real v[MAX_VARS];
    expect(fmi.get_real(c, out_vr, n_out, v), fmi2OK, "fmi2GetReal");
    printf("%s", label);
    for (size_t i = 0; i < n_out; i++) printf(" %u=%a", out_vr[i], v[i]);
    printf("\n");
}

static void many(int n, int cycles, int steps) {
    fmi2Component *c = calloc(n, sizeof *c);
    Environment *env = calloc(n, sizeof *env);
    char name[64], label[64];
    for (int cycle = 0; cycle < cycles; cycle++) {
        for (int k = 0; k < n; k++) {
            env[k].index = k;
            snprintf(name, sizeof name, "instance %d", k);
            c[k] = instantiate(name, &env[k], k % 2);
            initialise(c[k], 1 + k / 1000.0);
        }
        for (int s = 0; s < steps; s++)
            for (int k = 0; k < n; k++) step(c[k], s, 1 + k / 1000.0);
        for (int k = 0; k < n; k++) {
            snprintf(label, sizeof label, "cycle %d instance %d", cycle, k);
            print_outputs(label, c[k]);
            fmi.free_instance(c[k]);
        }
    }
    free(c);
    free(env);
}

static void log_messages(void) {
    Environment env = {7};
    fmi2Component c = instantiate("logged", &env, 1);
    initialise(c, 1);
    fmi2ValueReference unknown = 99999;
    fmi2Real x = 1;
    expect(fmi.set_real(c, &unknown, 1, &x), fmi2Error, "fmi2SetReal(unknown vr)");
    fmi.free_instance(c);
    c = instantiate("logged again", &env, 1);
    initialise(c, 1);
    expect(fmi.set_debug_logging(c, 0, 0, NULL), fmi2OK, "fmi2SetDebugLogging(off)");
    expect(fmi.do_step(c, 0.0, -STEP, 1), fmi2Error, "fmi2DoStep(negative step)");
    fmi.free_instance(c);
    c = instantiate("logged once more", &env, 0);
    fmi2String all = "logAll";
    expect(fmi.set_debug_logging(c, 1, 1, &all), fmi2OK, "fmi2SetDebugLogging(logAll)");
    initialise(c, 1);
    for (int s = 0; s < 100; s++) step(c, s, 1);
    fmi.free_instance(c);
    printf("log: done\n");
}

/* From step `before` on (the time of `state`, which `c` is in): `after` steps, the outputs;
 * back to `state` and the same steps again, the outputs again; then both are freed. */
static void continue_twice(fmi2Component c, fmi2FMUstate state, int before, int after) {
    for (int round = 0; round < 2; round++) {
        if (round) expect(fmi.set_state(c, state), fmi2OK, "fmi2SetFMUstate");
        for (int s = before; s < before + after; s++) step(c, s, 1);
        print_outputs("continued", c);
    }
    expect(fmi.free_state(c, &state), fmi2OK, "fmi2FreeFMUstate");
    fmi.free_instance(c);
}

static void save(const char *file, int before, int after) {
    Environment env = {0};
    fmi2Component c = instantiate("saved", &env, 0);
    initialise(c, 1);
    for (int s = 0; s < before; s++) step(c, s, 1);
    fmi2FMUstate state = NULL;
    expect(fmi.get_state(c, &state), fmi2OK, "fmi2GetFMUstate");
    size_t size = 0;
    expect(fmi.state_size(c, state, &size), fmi2OK, "fmi2SerializedFMUstateSize");
    fmi2Byte *bytes = malloc(size);
    expect(fmi.serialize(c, state, bytes, size), fmi2OK, "fmi2SerializeFMUstate");
    FILE *f = fopen(file, "wb");
    if (!f || fwrite(bytes, 1, size, f) != size || fclose(f) != 0) fail("cannot write the state");
    free(bytes);
    continue_twice(c, state, before, after);
}

static void load(const char *file, int before, int after) {
    FILE *f = fopen(file, "rb");
    if (!f) fail("cannot open the state file");
    static fmi2Byte bytes[1 << 20];
    size_t size = fread(bytes, 1, sizeof bytes, f);
    fclose(f);
    if (size == sizeof bytes) fail("the state file is larger than this program reads");
    Environment env = {0};
    fmi2Component c = instantiate("loaded", &env, 0);
    initialise(c, 1);
    fmi2FMUstate state = NULL;
    expect(fmi.deserialize(c, bytes, size, &state), fmi2OK, "fmi2DeSerializeFMUstate");
    expect(fmi.set_state(c, state), fmi2OK, "fmi2SetFMUstate");
    continue_twice(c, state, before, after);
}

static void parse_inputs(char *text) {
    for (char *item = strtok(text, ","); item; item = strtok(NULL, ",")) {
        if (n_in == MAX_VARS || sscanf(item, "%u=%lf", &in_vr[n_in], &in_value[n_in]) != 2)
            fail("INPUTS is vr=value,...");
        n_in++;
    }
}

static void parse_outputs(char *text) {
    for (char *item = strtok(text, ","); item; item = strtok(NULL, ",")) {
        if (n_out == MAX_VARS || sscanf(item, "%u", &out_vr[n_out]) != 1)
            fail("OUTPUTS is vr,vr,...");
        n_out++;
    }
}

int main(int argc, char **argv) {
    if (argc < 7) fail("usage: fmi_abi LIBRARY GUID RESOURCE_URI INPUTS OUTPUTS COMMAND [ARGS]");
    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "fmi_abi: %s\n", dlerror());
        return 1;
    }
    fmi.instantiate = symbol(library, "fmi2Instantiate");
    fmi.free_instance = symbol(library, "fmi2FreeInstance");
    fmi.setup = symbol(library, "fmi2SetupExperiment");
    fmi.enter_init = symbol(library, "fmi2EnterInitializationMode");
    fmi.exit_init = symbol(library, "fmi2ExitInitializationMode");
    fmi.set_real = symbol(library, "fmi2SetReal");
    fmi.get_real = symbol(library, "fmi2GetReal");
    fmi.do_step = symbol(library, "fmi2DoStep");
    fmi.set_debug_logging = symbol(library, "fmi2SetDebugLogging");
    fmi.get_state = symbol(library, "fmi2GetFMUstate");
    fmi.set_state = symbol(library, "fmi2SetFMUstate");
    fmi.free_state = symbol(library, "fmi2FreeFMUstate");
    fmi.state_size = symbol(library, "fmi2SerializedFMUstateSize");
    fmi.serialize = symbol(library, "fmi2SerializeFMUstate");
    fmi.deserialize = symbol(library, "fmi2DeSerializeFMUstate");
    guid = argv[2];
    resources = argv[3];
    parse_inputs(argv[4]);
    parse_outputs(argv[5]);
    const char *command = argv[6];
    if (!strcmp(command, "many") && argc == 10)
        many(atoi(argv[7]), atoi(argv[8]), atoi(argv[9]));
    else if (!strcmp(command, "log") && argc == 7)
        log_messages();
    else if (!strcmp(command, "save") && argc == 10)
        save(argv[7], atoi(argv[8]), atoi(argv[9]));
    else if (!strcmp(command, "load") && argc == 10)
        load(argv[7], atoi(argv[8]), atoi(argv[9]));
    else
        fail("unknown command or wrong number of arguments");
    fflush(stdout);
    dlclose(library);
    return 0;
}
