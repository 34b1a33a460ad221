/* The FMI 3.0 interface (Model Exchange and Co-Simulation) over the core in ocp_fmu_core.c.
 * Types: ocp_fmi3.h; the functions this FMU does not offer (Scheduled Execution is refused at
 * instantiation, other types, clocks, FMU states, derivatives): ocp_fmi3_optional.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ocp_fmi3.h"

static void fmi3_log(OcpInstance *core, int status, const char *category, const char *message) {
    Fmi3Instance *c = (Fmi3Instance *)core;
    if (c->log_message) c->log_message(core->environment, (fmi3Status)status, category, message);
}

fmi3Status ocp_fmi3_not_supported(void *c, const char *function, const char *why) {
    if (c == NULL) return fmi3Error;
    return (fmi3Status)ocp_error(CORE(c), "%s: not supported: %s", function, why);
}


static Fmi3Instance *instantiate(const char *function, fmi3String name, fmi3String token, int cosimulation,
                                 fmi3Boolean loggingOn, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    if (token == NULL || strcmp(token, OCP_GUID) != 0) {
        if (log)
            log(env, fmi3Error, "logStatusError",
                "the instantiation token does not match this FMU's modelDescription.xml (" OCP_GUID ")");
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
    return (fmi3Status)ocp_get_vector(CORE(c), "fmi3GetContinuousStateDerivatives", OCP_DERIVATIVES, derivatives, n);
}

FMI3_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 eventIndicators[], size_t n) {
    (void)eventIndicators;
    ENTER(c, "fmi3GetEventIndicators", OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_TERMINATED | OCP_ERRORED);
    return (fmi3Status)ocp_check_count(CORE(c), "fmi3GetEventIndicators", n, 0, "the event-indicator vector");
}

FMI3_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    ME_ONLY(c, "fmi3GetContinuousStates");
    ENTER(c, "fmi3GetContinuousStates", OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_TERMINATED | OCP_ERRORED);
    return (fmi3Status)ocp_get_vector(CORE(c), "fmi3GetContinuousStates", OCP_STATES, x, n);
}

FMI3_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t n) {
    ME_ONLY(c, "fmi3GetNominalsOfContinuousStates");
    ENTER(c, "fmi3GetNominalsOfContinuousStates", OCP_ANY_STATE);
    return (fmi3Status)ocp_get_vector(CORE(c), "fmi3GetNominalsOfContinuousStates", OCP_NOMINALS, nominals, n);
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
