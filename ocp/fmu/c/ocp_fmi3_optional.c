/* The FMI 3.0 functions this FMU does not offer (other variable types, FMU states, directional
 * derivatives, clocks): they exist, as the standard requires, and fail with a message. */
#include "ocp_fmi3.h"

#define not_supported ocp_fmi3_not_supported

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

FMI3_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                                const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr, (void)orders, (void)values, (void)nValues;
    if (c == NULL) return fmi3Error;
    return nvr == 0 ? fmi3OK : not_supported(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}
