/* The FMI 3.0 interface (Model Exchange and Co-Simulation) over the core in ocp_fmu_core.c.
 * The FMI 3.0 types are declared here as the standard defines them, so that the FMU builds from
 * its sources alone. Scheduled Execution, clocks and the non-Float64 types are not offered: their
 * functions exist, as the standard requires, and return fmi3Error with a message. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ocp_fmu_core.h"

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef float fmi3Float32;
typedef double fmi3Float64;
typedef int8_t fmi3Int8;
typedef uint8_t fmi3UInt8;
typedef int16_t fmi3Int16;
typedef uint16_t fmi3UInt16;
typedef int32_t fmi3Int32;
typedef uint32_t fmi3UInt32;
typedef int64_t fmi3Int64;
typedef uint64_t fmi3UInt64;
typedef bool fmi3Boolean;
typedef char fmi3Char;
typedef const fmi3Char *fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte *fmi3Binary;
typedef bool fmi3Clock;

typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef enum { fmi3IntervalNotYetKnown, fmi3IntervalUnchanged, fmi3IntervalChanged } fmi3IntervalQualifier;
typedef enum { fmi3Independent, fmi3Constant, fmi3Fixed, fmi3Tunable, fmi3Discrete, fmi3Dependent } fmi3DependencyKind;

typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64, fmi3Boolean, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean *, fmi3Float64 *);
typedef void (*fmi3ClockUpdateCallback)(fmi3InstanceEnvironment);
typedef void (*fmi3LockPreemptionCallback)(void);
typedef void (*fmi3UnlockPreemptionCallback)(void);

#if defined(_WIN32)
#define FMI3_EXPORT __declspec(dllexport)
#else
#define FMI3_EXPORT __attribute__((visibility("default")))
#endif

typedef struct {
    OcpInstance core;
    fmi3LogMessageCallback log_message;
    int event_mode_used;
} Fmi3Instance;

#define CORE(c) (&((Fmi3Instance *)(c))->core)
#define ENTER(c, F, STATES)                                                                                  \
    if ((c) == NULL) return fmi3Error;                                                                       \
    ocp_trace(CORE(c), "%s", F);                                                                             \
    if (!ocp_allowed(CORE(c), F, STATES)) return fmi3Error
#define ME_ONLY(c, F)                                                                                        \
    if ((c) == NULL) return fmi3Error;                                                                        \
    if (CORE(c)->cosimulation) return (fmi3Status)ocp_error(CORE(c), "%s: a model-exchange function called on a co-simulation instance", F)
#define CS_ONLY(c, F)                                                                                        \
    if ((c) == NULL) return fmi3Error;                                                                        \
    if (!CORE(c)->cosimulation) return (fmi3Status)ocp_error(CORE(c), "%s: a co-simulation function called on a model-exchange instance", F)

static void fmi3_log(OcpInstance *core, int status, const char *category, const char *message) {
    Fmi3Instance *c = (Fmi3Instance *)core;
    if (c->log_message) c->log_message(core->environment, (fmi3Status)status, category, message);
}

static fmi3Status not_supported(fmi3Instance c, const char *function, const char *why) {
    if (c == NULL) return fmi3Error;
    return (fmi3Status)ocp_error(CORE(c), "%s: not supported: %s", function, why);
}

static Fmi3Instance *instantiate(const char *function, fmi3String name, fmi3String token, int cosimulation,
                                 fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    if (token == NULL || strcmp(token, OCP_GUID) != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "the instantiation token does not match this FMU's modelDescription.xml");
        return NULL;
    }
    if ((cosimulation && !OCP_HAS_CO_SIMULATION) || (!cosimulation && !OCP_HAS_MODEL_EXCHANGE)) {
        if (log) log(env, fmi3Error, "logStatusError",
                     cosimulation ? "this FMU is model exchange only" : "this FMU is co-simulation only");
        return NULL;
    }
    Fmi3Instance *c = calloc(1, sizeof *c);
    if (c == NULL) {
        if (log) log(env, fmi3Error, "logStatusError", "out of memory");
        return NULL;
    }
    c->log_message = log;
    ocp_setup(&c->core, name, cosimulation, fmi3_log, env);
    c->core.log_warnings = loggingOn ? 1 : 0;
    (void)function;
    return c;
}

/* ---------------------------------------------------------------------------------------------- */

FMI3_EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

FMI3_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t nCategories,
                                           const fmi3String categories[]) {
    if (c == NULL) return fmi3Error;
    if (nCategories > 0 && categories == NULL)
        return (fmi3Status)ocp_error(CORE(c), "fmi3SetDebugLogging: categories is NULL");
    return (fmi3Status)ocp_set_logging(CORE(c), "fmi3SetDebugLogging", loggingOn, nCategories, categories);
}

FMI3_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                                      fmi3String resourcePath, fmi3Boolean visible,
                                                      fmi3Boolean loggingOn, fmi3InstanceEnvironment env,
                                                      fmi3LogMessageCallback logMessage) {
    (void)resourcePath;
    (void)visible;
    return instantiate("fmi3InstantiateModelExchange", instanceName, instantiationToken, 0, loggingOn, env,
                       logMessage);
}

FMI3_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference requiredIntermediateVariables[], size_t nRequiredIntermediateVariables,
    fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    Fmi3Instance *c = instantiate("fmi3InstantiateCoSimulation", instanceName, instantiationToken, 1, loggingOn, env,
                                  logMessage);
    if (c) c->event_mode_used = eventModeUsed ? 1 : 0;
    return c;
}

FMI3_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
    fmi3ClockUpdateCallback clockUpdate, fmi3LockPreemptionCallback lockPreemption,
    fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    if (logMessage) logMessage(env, fmi3Error, "logStatusError", "this FMU does not offer Scheduled Execution");
    return NULL;
}

FMI3_EXPORT void fmi3FreeInstance(fmi3Instance c) { free(c); }

FMI3_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined,
                                                   fmi3Float64 tolerance, fmi3Float64 startTime,
                                                   fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    ENTER(c, "fmi3EnterInitializationMode", OCP_INSTANTIATED);
    OcpInstance *core = CORE(c);
    if (!isfinite(startTime)) return (fmi3Status)ocp_error(core, "fmi3EnterInitializationMode: startTime is not finite");
    if (stopTimeDefined && !(stopTime >= startTime))
        return (fmi3Status)ocp_error(core, "fmi3EnterInitializationMode: stopTime %g is before startTime %g", stopTime,
                                     startTime);
    core->time = startTime;
    core->stop_time_defined = stopTimeDefined ? 1 : 0;
    core->stop_time = stopTime;
    return (fmi3Status)ocp_enter_initialization(core, "fmi3EnterInitializationMode");
}

FMI3_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    if (c == NULL) return fmi3Error;
    int status = ocp_exit_initialization(CORE(c), "fmi3ExitInitializationMode");
    if (status == OCP_OK && CORE(c)->cosimulation && ((Fmi3Instance *)c)->event_mode_used) CORE(c)->state = OCP_EVENT;
    return (fmi3Status)status;
}

FMI3_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    ENTER(c, "fmi3EnterEventMode", OCP_CONTINUOUS | OCP_STEP_COMPLETE);
    if (CORE(c)->cosimulation && !((Fmi3Instance *)c)->event_mode_used)
        return (fmi3Status)ocp_error(CORE(c), "fmi3EnterEventMode: the instance was created with eventModeUsed false");
    CORE(c)->state = OCP_EVENT;
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3Terminate(fmi3Instance c) {
    ENTER(c, "fmi3Terminate", OCP_EVENT | OCP_CONTINUOUS | OCP_STEP_COMPLETE);
    CORE(c)->state = OCP_TERMINATED;
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3Reset(fmi3Instance c) {
    if (c == NULL) return fmi3Error;
    ocp_reset(CORE(c));
    return fmi3OK;
}

#define GET_STATES (OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_STEP_COMPLETE | OCP_TERMINATED | OCP_ERRORED)

FMI3_EXPORT fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      fmi3Float64 values[], size_t nValues) {
    ENTER(c, "fmi3GetFloat64", GET_STATES);
    if (ocp_check_count(CORE(c), "fmi3GetFloat64", nValues, nvr, "values (all variables are scalars)") != OCP_OK)
        return fmi3Error;
    if (nvr > 0 && (vr == NULL || values == NULL))
        return (fmi3Status)ocp_error(CORE(c), "fmi3GetFloat64: valueReferences or values is NULL");
    for (size_t i = 0; i < nvr; ++i) {
        int status = ocp_get_real(CORE(c), "fmi3GetFloat64", vr[i], &values[i]);
        if (status != OCP_OK) return (fmi3Status)status;
    }
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      const fmi3Float64 values[], size_t nValues) {
    if (c == NULL) return fmi3Error;
    ocp_trace(CORE(c), "fmi3SetFloat64");
    if (ocp_check_count(CORE(c), "fmi3SetFloat64", nValues, nvr, "values (all variables are scalars)") != OCP_OK)
        return fmi3Error;
    if (nvr > 0 && (vr == NULL || values == NULL))
        return (fmi3Status)ocp_error(CORE(c), "fmi3SetFloat64: valueReferences or values is NULL");
    for (size_t i = 0; i < nvr; ++i) {
        int status = ocp_set_real(CORE(c), "fmi3SetFloat64", vr[i], values[i]);
        if (status != OCP_OK) return (fmi3Status)status;
    }
    return fmi3OK;
}

#define NO_VARIABLES_OF_TYPE(NAME, TYPE, CONST)                                                              \
    FMI3_EXPORT fmi3Status NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CONST TYPE values[], \
                                size_t nValues) {                                                            \
        (void)vr;                                                                                            \
        (void)values;                                                                                        \
        (void)nValues;                                                                                       \
        if (c == NULL) return fmi3Error;                                                                     \
        if (nvr == 0) return fmi3OK;                                                                         \
        return (fmi3Status)ocp_error(CORE(c), "%s: this model has only Float64 variables", #NAME);         \
    }
NO_VARIABLES_OF_TYPE(fmi3GetFloat32, fmi3Float32, )
NO_VARIABLES_OF_TYPE(fmi3GetInt8, fmi3Int8, )
NO_VARIABLES_OF_TYPE(fmi3GetUInt8, fmi3UInt8, )
NO_VARIABLES_OF_TYPE(fmi3GetInt16, fmi3Int16, )
NO_VARIABLES_OF_TYPE(fmi3GetUInt16, fmi3UInt16, )
NO_VARIABLES_OF_TYPE(fmi3GetInt32, fmi3Int32, )
NO_VARIABLES_OF_TYPE(fmi3GetUInt32, fmi3UInt32, )
NO_VARIABLES_OF_TYPE(fmi3GetInt64, fmi3Int64, )
NO_VARIABLES_OF_TYPE(fmi3GetUInt64, fmi3UInt64, )
NO_VARIABLES_OF_TYPE(fmi3GetBoolean, fmi3Boolean, )
NO_VARIABLES_OF_TYPE(fmi3GetString, fmi3String, )
NO_VARIABLES_OF_TYPE(fmi3SetFloat32, fmi3Float32, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt8, fmi3Int8, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt8, fmi3UInt8, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt16, fmi3Int16, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt16, fmi3UInt16, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt32, fmi3Int32, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt32, fmi3UInt32, const)
NO_VARIABLES_OF_TYPE(fmi3SetInt64, fmi3Int64, const)
NO_VARIABLES_OF_TYPE(fmi3SetUInt64, fmi3UInt64, const)
NO_VARIABLES_OF_TYPE(fmi3SetBoolean, fmi3Boolean, const)
NO_VARIABLES_OF_TYPE(fmi3SetString, fmi3String, const)

FMI3_EXPORT fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[],
                                     fmi3Binary values[], size_t nValues) {
    (void)vr, (void)sizes, (void)values, (void)nValues;
    if (c == NULL) return fmi3Error;
    return nvr == 0 ? fmi3OK : not_supported(c, "fmi3GetBinary", "this model has only Float64 variables");
}
FMI3_EXPORT fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                                     const fmi3Binary values[], size_t nValues) {
    (void)vr, (void)sizes, (void)values, (void)nValues;
    if (c == NULL) return fmi3Error;
    return nvr == 0 ? fmi3OK : not_supported(c, "fmi3SetBinary", "this model has only Float64 variables");
}
FMI3_EXPORT fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    (void)vr, (void)values;
    if (c == NULL) return fmi3Error;
    return nvr == 0 ? fmi3OK : not_supported(c, "fmi3GetClock", "this model has no clocks");
}
FMI3_EXPORT fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Clock values[]) {
    (void)vr, (void)values;
    if (c == NULL) return fmi3Error;
    return nvr == 0 ? fmi3OK : not_supported(c, "fmi3SetClock", "this model has no clocks");
}

FMI3_EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr, size_t *n) {
    (void)vr, (void)n;
    return not_supported(c, "fmi3GetNumberOfVariableDependencies", "providesPerElementDependencies is false");
}
FMI3_EXPORT fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent,
                                                   size_t elementIndicesOfDependent[],
                                                   fmi3ValueReference independents[],
                                                   size_t elementIndicesOfIndependents[],
                                                   fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
    (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents;
    (void)dependencyKinds, (void)nDependencies;
    return not_supported(c, "fmi3GetVariableDependencies", "providesPerElementDependencies is false");
}

FMI3_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) {
    (void)s;
    return not_supported(c, "fmi3GetFMUState", "canGetAndSetFMUState is false");
}
FMI3_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) {
    (void)s;
    return not_supported(c, "fmi3SetFMUState", "canGetAndSetFMUState is false");
}
FMI3_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) {
    (void)s;
    return not_supported(c, "fmi3FreeFMUState", "canGetAndSetFMUState is false");
}
FMI3_EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) {
    (void)s, (void)n;
    return not_supported(c, "fmi3SerializedFMUStateSize", "canSerializeFMUState is false");
}
FMI3_EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) {
    (void)s, (void)b, (void)n;
    return not_supported(c, "fmi3SerializeFMUState", "canSerializeFMUState is false");
}
FMI3_EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    (void)b, (void)n, (void)s;
    return not_supported(c, "fmi3DeserializeFMUState", "canSerializeFMUState is false");
}
FMI3_EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[],
                                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity;
    (void)nSensitivity;
    return not_supported(c, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is false");
}
FMI3_EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference unknowns[],
                                                size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,
                                                const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
                                                size_t nSensitivity) {
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity;
    (void)nSensitivity;
    return not_supported(c, "fmi3GetAdjointDerivative", "providesAdjointDerivatives is false");
}

FMI3_EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) {
    return not_supported(c, "fmi3EnterConfigurationMode", "this model has no structural parameters");
}
FMI3_EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) {
    return not_supported(c, "fmi3ExitConfigurationMode", "this model has no structural parameters");
}

#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wunused-parameter" /* the clock functions below ignore their arguments */
#endif
#define NO_CLOCKS(NAME, ...)                                                                                 \
    FMI3_EXPORT fmi3Status NAME(fmi3Instance c, __VA_ARGS__) { return not_supported(c, #NAME, "this model has no clocks"); }
NO_CLOCKS(fmi3GetIntervalDecimal, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 intervals[],
          fmi3IntervalQualifier qualifiers[])
NO_CLOCKS(fmi3GetIntervalFraction, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
          fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
NO_CLOCKS(fmi3GetShiftDecimal, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[])
NO_CLOCKS(fmi3GetShiftFraction, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
          fmi3UInt64 resolutions[])
NO_CLOCKS(fmi3SetIntervalDecimal, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 intervals[])
NO_CLOCKS(fmi3SetIntervalFraction, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt64 counters[],
          const fmi3UInt64 resolutions[])
NO_CLOCKS(fmi3SetShiftDecimal, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[])
NO_CLOCKS(fmi3SetShiftFraction, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt64 counters[],
          const fmi3UInt64 resolutions[])
NO_CLOCKS(fmi3ActivateModelPartition, fmi3ValueReference clockReference, fmi3Float64 activationTime)

FMI3_EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) {
    ENTER(c, "fmi3EvaluateDiscreteStates", OCP_EVENT | OCP_INITIALIZATION);
    return fmi3OK; /* no discrete states */
}

FMI3_EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *discreteStatesNeedUpdate,
                                                fmi3Boolean *terminateSimulation,
                                                fmi3Boolean *nominalsOfContinuousStatesChanged,
                                                fmi3Boolean *valuesOfContinuousStatesChanged,
                                                fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime) {
    ENTER(c, "fmi3UpdateDiscreteStates", OCP_EVENT);
    if (discreteStatesNeedUpdate) *discreteStatesNeedUpdate = false;
    if (terminateSimulation) *terminateSimulation = false;
    if (nominalsOfContinuousStatesChanged) *nominalsOfContinuousStatesChanged = false;
    if (valuesOfContinuousStatesChanged) *valuesOfContinuousStatesChanged = false;
    if (nextEventTimeDefined) *nextEventTimeDefined = false;
    if (nextEventTime) *nextEventTime = 0.0;
    return fmi3OK;
}

/* ---------------------------------------------------------------------------------------------- */
/* Model Exchange */

FMI3_EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    ME_ONLY(c, "fmi3EnterContinuousTimeMode");
    ENTER(c, "fmi3EnterContinuousTimeMode", OCP_EVENT);
    CORE(c)->state = OCP_CONTINUOUS;
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                                   fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    ENTER(c, "fmi3CompletedIntegratorStep", OCP_CONTINUOUS);
    if (enterEventMode) *enterEventMode = false;
    if (terminateSimulation) *terminateSimulation = false;
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
    if (c == NULL) return fmi3Error;
    ME_ONLY(c, "fmi3SetTime");
    return (fmi3Status)ocp_set_time(CORE(c), "fmi3SetTime", time);
}

FMI3_EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    if (c == NULL) return fmi3Error;
    ME_ONLY(c, "fmi3SetContinuousStates");
    if (n > 0 && x == NULL) return (fmi3Status)ocp_error(CORE(c), "fmi3SetContinuousStates: x is NULL");
    return (fmi3Status)ocp_set_states(CORE(c), "fmi3SetContinuousStates", x, n);
}

FMI3_EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 derivatives[], size_t n) {
    ME_ONLY(c, "fmi3GetContinuousStateDerivatives");
    ENTER(c, "fmi3GetContinuousStateDerivatives", OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_TERMINATED | OCP_ERRORED);
    if (ocp_check_count(CORE(c), "fmi3GetContinuousStateDerivatives", n, OCP_NX, "the derivative vector") != OCP_OK)
        return fmi3Error;
    if (n > 0 && derivatives == NULL)
        return (fmi3Status)ocp_error(CORE(c), "fmi3GetContinuousStateDerivatives: derivatives is NULL");
    int status = ocp_derivatives(CORE(c));
    if (status != OCP_OK) return (fmi3Status)status;
    for (size_t i = 0; i < n; ++i) derivatives[i] = CORE(c)->xdot[i];
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 eventIndicators[], size_t n) {
    (void)eventIndicators;
    ENTER(c, "fmi3GetEventIndicators", OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_TERMINATED | OCP_ERRORED);
    return (fmi3Status)ocp_check_count(CORE(c), "fmi3GetEventIndicators", n, 0, "the event-indicator vector");
}

FMI3_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    ME_ONLY(c, "fmi3GetContinuousStates");
    ENTER(c, "fmi3GetContinuousStates", OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_TERMINATED | OCP_ERRORED);
    if (ocp_check_count(CORE(c), "fmi3GetContinuousStates", n, OCP_NX, "the state vector") != OCP_OK) return fmi3Error;
    if (n > 0 && x == NULL) return (fmi3Status)ocp_error(CORE(c), "fmi3GetContinuousStates: x is NULL");
    for (size_t i = 0; i < n; ++i) x[i] = CORE(c)->x[i];
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t n) {
    ME_ONLY(c, "fmi3GetNominalsOfContinuousStates");
    ENTER(c, "fmi3GetNominalsOfContinuousStates", OCP_ANY_STATE);
    if (ocp_check_count(CORE(c), "fmi3GetNominalsOfContinuousStates", n, OCP_NX, "the nominal vector") != OCP_OK)
        return fmi3Error;
    if (n > 0 && nominals == NULL)
        return (fmi3Status)ocp_error(CORE(c), "fmi3GetNominalsOfContinuousStates: nominals is NULL");
    for (size_t i = 0; i < n; ++i) nominals[i] = OCP_X_NOMINAL[i];
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    if (c == NULL || n == NULL) return fmi3Error;
    *n = 0;
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    if (c == NULL || n == NULL) return fmi3Error;
    *n = OCP_NX;
    return fmi3OK;
}

/* ---------------------------------------------------------------------------------------------- */
/* Co-Simulation */

FMI3_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    CS_ONLY(c, "fmi3EnterStepMode");
    ENTER(c, "fmi3EnterStepMode", OCP_EVENT);
    CORE(c)->state = OCP_STEP_COMPLETE;
    return fmi3OK;
}

FMI3_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                                const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr, (void)orders, (void)values, (void)nValues;
    if (c == NULL) return fmi3Error;
    return nvr == 0 ? fmi3OK : not_supported(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

FMI3_EXPORT fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint,
                                  fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                  fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                                  fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) return fmi3Error;
    ocp_trace(CORE(c), "fmi3DoStep");
    CS_ONLY(c, "fmi3DoStep");
    int status = ocp_do_step(CORE(c), "fmi3DoStep", currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded) *eventHandlingNeeded = false;
    if (terminateSimulation) *terminateSimulation = false;
    if (earlyReturn) *earlyReturn = false;
    if (lastSuccessfulTime) *lastSuccessfulTime = CORE(c)->time;
    return (fmi3Status)status;
}
