/* The FMI 2.0 types, declared here as the standard defines them so that the FMU builds from its
 * sources alone, and what the interface files ocp_fmi2.c and ocp_fmi2_optional.c share. */
#ifndef OCP_FMI2_H
#define OCP_FMI2_H

#include <stddef.h>

#include "ocp_fmu_core.h"

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

#if defined(_WIN32)
#define FMI2_EXPORT __declspec(dllexport)
#else
#define FMI2_EXPORT __attribute__((visibility("default")))
#endif

typedef struct {
    OcpInstance core;
    fmi2CallbackFunctions callbacks;
    int own_memory; /* allocated with calloc (not the master's allocateMemory) */
} Fmi2Instance;

#define CORE(c) (&((Fmi2Instance *)(c))->core)
#define ENTER(c, F, STATES)                                                                                  \
    if ((c) == NULL) return fmi2Error;                                                                       \
    ocp_trace(CORE(c), "%s", F);                                                                             \
    if (!ocp_allowed(CORE(c), F, STATES)) return fmi2Error

#define ME_ONLY(c, F)                                                                                        \
    if ((c) == NULL) return fmi2Error;                                                                        \
    if (CORE(c)->cosimulation) return (fmi2Status)ocp_error(CORE(c), "%s: a model-exchange function called on a co-simulation instance", F)
#define CS_ONLY(c, F)                                                                                        \
    if ((c) == NULL) return fmi2Error;                                                                        \
    if (!CORE(c)->cosimulation) return (fmi2Status)ocp_error(CORE(c), "%s: a co-simulation function called on a model-exchange instance", F)

fmi2Status ocp_fmi2_not_supported(void *c, const char *function, const char *why);

#endif
