/* The FMI 3.0 types, declared here as the standard defines them so that the FMU builds from its
 * sources alone, and what the interface files ocp_fmi3.c and ocp_fmi3_optional.c share. */
#ifndef OCP_FMI3_H
#define OCP_FMI3_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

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

fmi3Status ocp_fmi3_not_supported(void *c, const char *function, const char *why);

#endif
