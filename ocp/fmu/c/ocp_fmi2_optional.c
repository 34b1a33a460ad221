/* The FMI 2.0 functions this FMU does not offer (other variable types, FMU states, directional
 * derivatives, asynchronous steps): they exist, as the standard requires, and fail with a message. */
#include "ocp_fmi2.h"

#define not_supported ocp_fmi2_not_supported

#define NO_VARIABLES_OF_TYPE(NAME, TYPE, CONST)                                                              \
    FMI2_EXPORT fmi2Status NAME(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, CONST TYPE value[]) { \
        (void)vr;                                                                                            \
        (void)value;                                                                                         \
        if (c == NULL) return fmi2Error;                                                                     \
        if (nvr == 0) return fmi2OK;                                                                         \
        return (fmi2Status)ocp_error(CORE(c), "%s: this model has only Real variables", #NAME);            \
    }
NO_VARIABLES_OF_TYPE(fmi2GetInteger, fmi2Integer, )
NO_VARIABLES_OF_TYPE(fmi2GetBoolean, fmi2Boolean, )
NO_VARIABLES_OF_TYPE(fmi2GetString, fmi2String, )
NO_VARIABLES_OF_TYPE(fmi2SetInteger, fmi2Integer, const)
NO_VARIABLES_OF_TYPE(fmi2SetBoolean, fmi2Boolean, const)
NO_VARIABLES_OF_TYPE(fmi2SetString, fmi2String, const)

FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return not_supported(c, "fmi2GetFMUstate", "canGetAndSetFMUstate is false");
}
FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    (void)s;
    return not_supported(c, "fmi2SetFMUstate", "canGetAndSetFMUstate is false");
}
FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return not_supported(c, "fmi2FreeFMUstate", "canGetAndSetFMUstate is false");
}
FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s;
    (void)n;
    return not_supported(c, "fmi2SerializedFMUstateSize", "canSerializeFMUstate is false");
}
FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s;
    (void)b;
    (void)n;
    return not_supported(c, "fmi2SerializeFMUstate", "canSerializeFMUstate is false");
}
FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)b;
    (void)n;
    (void)s;
    return not_supported(c, "fmi2DeSerializeFMUstate", "canSerializeFMUstate is false");
}
FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vu[], size_t nu,
                                                    const fmi2ValueReference vk[], size_t nk,
                                                    const fmi2Real dvk[], fmi2Real dvu[]) {
    (void)vu;
    (void)nu;
    (void)vk;
    (void)nk;
    (void)dvk;
    (void)dvu;
    return not_supported(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false");
}


FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr;
    (void)order;
    (void)value;
    if (c == NULL) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    return not_supported(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false (inputs are held over a step)");
}

FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[]) {
    (void)vr;
    (void)order;
    (void)value;
    if (c == NULL) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    return not_supported(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
    return not_supported(c, "fmi2CancelStep", "steps are never asynchronous");
}

/* Status the slave cannot give is fmi2Discard (FMI 2.0 §4.2.3), not an error: the instance goes on. */
static fmi2Status no_status(fmi2Component c, const char *function, const char *why) {
    if (c == NULL) return fmi2Error;
    CS_ONLY(c, function);
    ocp_warning(CORE(c), "%s: %s", function, why);
    return fmi2Discard;
}

FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s;
    (void)value;
    return no_status(c, "fmi2GetStatus", "steps are never asynchronous: no pending status");
}

FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (c == NULL) return fmi2Error;
    CS_ONLY(c, "fmi2GetRealStatus");
    if (s == fmi2LastSuccessfulTime && value != NULL) {
        *value = CORE(c)->time;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime is reported");
}

FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s;
    (void)value;
    return no_status(c, "fmi2GetIntegerStatus", "no integer status");
}

FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    if (c == NULL) return fmi2Error;
    CS_ONLY(c, "fmi2GetBooleanStatus");
    if (s == fmi2Terminated && value != NULL) {
        *value = fmi2False;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetBooleanStatus", "only fmi2Terminated is reported");
}

FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    (void)value;
    return no_status(c, "fmi2GetStringStatus", "no string status");
}
