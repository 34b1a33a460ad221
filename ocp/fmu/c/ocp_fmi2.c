/* The FMI 2.0 interface (Model Exchange and Co-Simulation) over the core in ocp_fmu_core.c.
 * Types: ocp_fmi2.h; the functions this FMU does not offer: ocp_fmi2_optional.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ocp_fmi2.h"

/* FMI 2.0 loggers read the message as a format string: a '%' is doubled */
static void fmi2_log(OcpInstance *core, int status, const char *category, const char *message) {
    Fmi2Instance *c = (Fmi2Instance *)core;
    char escaped[1024];
    size_t j = 0;
    for (size_t i = 0; message[i] != '\0' && j + 2 < sizeof escaped; ++i) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    if (c->callbacks.logger)
        c->callbacks.logger(c->callbacks.componentEnvironment, core->name, (fmi2Status)status, category, escaped);
}

fmi2Status ocp_fmi2_not_supported(void *c, const char *function, const char *why) {
    if (c == NULL) return fmi2Error;
    return (fmi2Status)ocp_error(CORE(c), "%s: not supported: %s", function, why);
}

/* ---------------------------------------------------------------------------------------------- */

FMI2_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

/* A message before there is an instance: formatted here, '%' doubled, as fmi2_log does. */
static void early_log(fmi2CallbackLogger logger, fmi2ComponentEnvironment env, const char *name, const char *text) {
    char escaped[512];
    size_t j = 0;
    if (!logger) return;
    for (size_t i = 0; text[i] != '\0' && j + 2 < sizeof escaped; ++i) {
        if (text[i] == '%') escaped[j++] = '%';
        escaped[j++] = text[i];
    }
    escaped[j] = '\0';
    logger(env, name, fmi2Error, "logStatusError", escaped);
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation;
    (void)visible;
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    fmi2ComponentEnvironment env = functions ? functions->componentEnvironment : NULL;
    const char *name = instanceName ? instanceName : "";
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        early_log(logger, env, name, "fmi2Instantiate: unknown fmuType (0 model exchange, 1 co-simulation)");
        return NULL;
    }
#if !OCP_HAS_MODEL_EXCHANGE
    if (fmuType == fmi2ModelExchange) {
        early_log(logger, env, name, "fmi2Instantiate: this FMU is co-simulation only");
        return NULL;
    }
#endif
#if !OCP_HAS_CO_SIMULATION
    if (fmuType == fmi2CoSimulation) {
        early_log(logger, env, name, "fmi2Instantiate: this FMU is model exchange only");
        return NULL;
    }
#endif
    if (fmuGUID == NULL || strcmp(fmuGUID, OCP_GUID) != 0) {
        early_log(logger, env, name, "fmi2Instantiate: the GUID does not match this FMU's modelDescription.xml (" OCP_GUID ")");
        return NULL;
    }
    Fmi2Instance *c;
    int own = !(functions && functions->allocateMemory && functions->freeMemory); /* the master's pair, or ours */
    c = own ? calloc(1, sizeof *c) : functions->allocateMemory(1, sizeof *c);
    if (c == NULL) {
        early_log(logger, env, name, "fmi2Instantiate: out of memory");
        return NULL;
    }
    if (functions) c->callbacks = *functions;
    else memset(&c->callbacks, 0, sizeof c->callbacks);
    c->own_memory = own;
    ocp_setup(&c->core, name, fmuType == fmi2CoSimulation, fmi2_log, env);
    c->core.log_calls = 0;
    c->core.log_warnings = loggingOn ? 1 : 0;
    return c;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
    if (c == NULL) return;
    Fmi2Instance *inst = (Fmi2Instance *)c;
    if (inst->own_memory) free(inst);
    else inst->callbacks.freeMemory(inst);
}

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                           const fmi2String categories[]) {
    if (c == NULL) return fmi2Error;
    if (nCategories > 0 && categories == NULL)
        return (fmi2Status)ocp_error(CORE(c), "fmi2SetDebugLogging: categories is NULL");
    return (fmi2Status)ocp_set_logging(CORE(c), "fmi2SetDebugLogging", loggingOn, nCategories, categories);
}

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                           fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    ENTER(c, "fmi2SetupExperiment", OCP_INSTANTIATED);
    OcpInstance *core = CORE(c);
    if (!isfinite(startTime)) return (fmi2Status)ocp_error(core, "fmi2SetupExperiment: startTime is not finite");
    if (stopTimeDefined && !(stopTime >= startTime))
        return (fmi2Status)ocp_error(core, "fmi2SetupExperiment: stopTime %g is before startTime %g", stopTime,
                                     startTime);
    core->time = startTime;
    core->stop_time_defined = stopTimeDefined ? 1 : 0;
    core->stop_time = stopTime;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    return (fmi2Status)ocp_enter_initialization(CORE(c), "fmi2EnterInitializationMode");
}

FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    return (fmi2Status)ocp_exit_initialization(CORE(c), "fmi2ExitInitializationMode");
}

FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    ENTER(c, "fmi2Terminate", OCP_EVENT | OCP_CONTINUOUS | OCP_STEP_COMPLETE);
    CORE(c)->state = OCP_TERMINATED;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    if (c == NULL) return fmi2Error;
    ocp_reset(CORE(c));
    return fmi2OK;
}

#define GET_STATES (OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_STEP_COMPLETE | OCP_TERMINATED | OCP_ERRORED)

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    ENTER(c, "fmi2GetReal", GET_STATES);
    if (nvr > 0 && (vr == NULL || value == NULL))
        return (fmi2Status)ocp_error(CORE(c), "fmi2GetReal: vr or value is NULL");
    for (size_t i = 0; i < nvr; ++i) {
        int status = ocp_get_real(CORE(c), "fmi2GetReal", vr[i], &value[i]);
        if (status != OCP_OK) return (fmi2Status)status;
    }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[]) {
    if (c == NULL) return fmi2Error;
    ocp_trace(CORE(c), "fmi2SetReal");
    if (nvr > 0 && (vr == NULL || value == NULL))
        return (fmi2Status)ocp_error(CORE(c), "fmi2SetReal: vr or value is NULL");
    for (size_t i = 0; i < nvr; ++i) {
        int status = ocp_set_real(CORE(c), "fmi2SetReal", vr[i], value[i]);
        if (status != OCP_OK) return (fmi2Status)status;
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------------- */
/* Model Exchange */

FMI2_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) {
    ME_ONLY(c, "fmi2EnterEventMode");
    ENTER(c, "fmi2EnterEventMode", OCP_EVENT | OCP_CONTINUOUS);
    CORE(c)->state = OCP_EVENT;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    ME_ONLY(c, "fmi2NewDiscreteStates");
    ENTER(c, "fmi2NewDiscreteStates", OCP_EVENT);
    if (info == NULL) return (fmi2Status)ocp_error(CORE(c), "fmi2NewDiscreteStates: eventInfo is NULL");
    memset(info, 0, sizeof *info);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    ME_ONLY(c, "fmi2EnterContinuousTimeMode");
    ENTER(c, "fmi2EnterContinuousTimeMode", OCP_EVENT);
    CORE(c)->state = OCP_CONTINUOUS;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                                   fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    ME_ONLY(c, "fmi2CompletedIntegratorStep");
    ENTER(c, "fmi2CompletedIntegratorStep", OCP_CONTINUOUS);
    if (enterEventMode) *enterEventMode = fmi2False;
    if (terminateSimulation) *terminateSimulation = fmi2False;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    if (c == NULL) return fmi2Error;
    ME_ONLY(c, "fmi2SetTime");
    return (fmi2Status)ocp_set_time(CORE(c), "fmi2SetTime", time);
}

FMI2_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    if (c == NULL) return fmi2Error;
    ME_ONLY(c, "fmi2SetContinuousStates");
    if (nx > 0 && x == NULL) return (fmi2Status)ocp_error(CORE(c), "fmi2SetContinuousStates: x is NULL");
    return (fmi2Status)ocp_set_states(CORE(c), "fmi2SetContinuousStates", x, nx);
}

FMI2_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    ME_ONLY(c, "fmi2GetDerivatives");
    ENTER(c, "fmi2GetDerivatives", OCP_EVENT | OCP_CONTINUOUS | OCP_TERMINATED | OCP_ERRORED);
    return (fmi2Status)ocp_get_vector(CORE(c), "fmi2GetDerivatives", OCP_DERIVATIVES, derivatives, nx);
}

FMI2_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    (void)eventIndicators;
    ENTER(c, "fmi2GetEventIndicators", OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_TERMINATED | OCP_ERRORED);
    return (fmi2Status)ocp_check_count(CORE(c), "fmi2GetEventIndicators", ni, 0, "the event-indicator vector");
}

FMI2_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    ME_ONLY(c, "fmi2GetContinuousStates");
    ENTER(c, "fmi2GetContinuousStates", OCP_INITIALIZATION | OCP_EVENT | OCP_CONTINUOUS | OCP_TERMINATED | OCP_ERRORED);
    return (fmi2Status)ocp_get_vector(CORE(c), "fmi2GetContinuousStates", OCP_STATES, x, nx);
}

FMI2_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    ME_ONLY(c, "fmi2GetNominalsOfContinuousStates");
    ENTER(c, "fmi2GetNominalsOfContinuousStates", OCP_ANY_STATE);
    return (fmi2Status)ocp_get_vector(CORE(c), "fmi2GetNominalsOfContinuousStates", OCP_NOMINALS, x_nominal, nx);
}

/* ---------------------------------------------------------------------------------------------- */
/* Co-Simulation */

FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) return fmi2Error;
    ocp_trace(CORE(c), "fmi2DoStep");
    CS_ONLY(c, "fmi2DoStep");
    return (fmi2Status)ocp_do_step(CORE(c), "fmi2DoStep", currentCommunicationPoint, communicationStepSize);
}