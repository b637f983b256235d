/* FMI 3.0 co-simulation API of the freeflyer plant FMU: a thin mapping onto ff_fmu.c.
 * Every function of fmi3Functions.h is defined; those outside co-simulation without event
 * mode return fmi3Error with a logged reason. */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "ff_fmu.h"

/* value references are passed on as unsigned int: same type as fmi3ValueReference (uint32_t) */
typedef char ff3_vr_check[sizeof(fmi3ValueReference) == sizeof(unsigned int) ? 1 : -1];
typedef char ff3_int_check[sizeof(fmi3Int32) == sizeof(int) ? 1 : -1];

typedef struct {
  fmi3InstanceEnvironment env;
  fmi3LogMessageCallback log;
} ff3_host;

static void ff3_log(void* host, const char* instance_name, ff_status status, const char* category,
                    const char* message) {
  const ff3_host* h = (const ff3_host*)host;
  (void)instance_name;
  if (h->log) h->log(h->env, (fmi3Status)status, category, message);
}

#define INSTANCE                            \
  ff_instance* c = (ff_instance*)instance; \
  if (!c) return fmi3Error;

#define VR(vr) ((const unsigned int*)(vr))

static fmi3Status count_check(ff_instance* c, size_t nvr, size_t nValues) {
  if (nvr != nValues)
    return (fmi3Status)ff_log(c, FF_ERROR, "nValues = %lu differs from nValueReferences = %lu (all variables are scalars)",
                              (unsigned long)nValues, (unsigned long)nvr);
  return fmi3OK;
}

/* ------------------------------------------------------------------ inquire, logging */

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
  INSTANCE
  return (fmi3Status)ff_set_debug_logging(c, loggingOn, nCategories, categories);
}

/* ------------------------------------------------------------------- instantiation */

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
  ff3_host* host;
  ff_instance* c;
  (void)resourcePath; (void)visible; (void)earlyReturnAllowed; (void)requiredIntermediateVariables;
  (void)intermediateUpdate;
  if (!instantiationToken || strcmp(instantiationToken, FF_INSTANTIATION_TOKEN) != 0) {
    if (logMessage)
      logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                 "fmi3InstantiateCoSimulation: the instantiationToken does not match this FMU's modelDescription.xml");
    return NULL;
  }
  if (eventModeUsed) {
    if (logMessage)
      logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                 "fmi3InstantiateCoSimulation: this FMU has no event mode (hasEventMode is false)");
    return NULL;
  }
  if (nRequiredIntermediateVariables > 0) {
    if (logMessage)
      logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                 "fmi3InstantiateCoSimulation: this FMU provides no intermediate updates");
    return NULL;
  }
  host = (ff3_host*)calloc(1, sizeof(ff3_host));
  if (!host) return NULL;
  host->env = instanceEnvironment;
  host->log = logMessage;
  c = ff_new(instanceName, host, ff3_log, loggingOn, calloc, free);
  if (!c) free(host);
  return (fmi3Instance)c;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
  ff3_host* host;
  ff_instance* c;
  (void)resourcePath; (void)visible;
  if (!instantiationToken || strcmp(instantiationToken, FF_INSTANTIATION_TOKEN) != 0) {
    if (logMessage)
      logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                 "fmi3InstantiateModelExchange: the instantiationToken does not match this FMU's modelDescription.xml");
    return NULL;
  }
  host = (ff3_host*)calloc(1, sizeof(ff3_host));
  if (!host) return NULL;
  host->env = instanceEnvironment;
  host->log = logMessage;
  c = ff_new(instanceName, host, ff3_log, loggingOn, calloc, free);
  if (!c) free(host);
  else ff_set_model_exchange(c, 1);
  return (fmi3Instance)c;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
  (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
  (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
  if (logMessage)
    logMessage(instanceEnvironment, fmi3Error, "logStatusError",
               "fmi3InstantiateScheduledExecution: this FMU supports co-simulation only");
  return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
  ff_instance* c = (ff_instance*)instance;
  void* host;
  if (!c) return;
  host = ff_host(c);
  ff_free(c);
  free(host);
}

/* ----------------------------------------------------------------------- life cycle */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
  ff_status status;
  INSTANCE
  (void)stopTimeDefined; (void)stopTime;
  status = ff_setup(c, toleranceDefined, tolerance, startTime);
  if (status != FF_OK) return (fmi3Status)status;
  return (fmi3Status)ff_enter_init(c);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
  INSTANCE
  return (fmi3Status)ff_exit_init(c);
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
  INSTANCE
  if (ff_is_model_exchange(c)) return fmi3OK; /* no events: event and continuous-time mode are one */
  return (fmi3Status)ff_unsupported(c, "fmi3EnterEventMode (co-simulation without event mode)");
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
  INSTANCE
  return (fmi3Status)ff_terminate(c);
}

fmi3Status fmi3Reset(fmi3Instance instance) {
  INSTANCE
  return (fmi3Status)ff_reset(c);
}

/* --------------------------------------------------------------------------- values */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
  INSTANCE
  if (count_check(c, nValueReferences, nValues) != fmi3OK) return fmi3Error;
  return (fmi3Status)ff_get_real(c, VR(valueReferences), nValueReferences, values);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
  INSTANCE
  if (count_check(c, nValueReferences, nValues) != fmi3OK) return fmi3Error;
  return (fmi3Status)ff_set_real(c, VR(valueReferences), nValueReferences, values);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues) {
  INSTANCE
  if (count_check(c, nValueReferences, nValues) != fmi3OK) return fmi3Error;
  return (fmi3Status)ff_get_int(c, VR(valueReferences), nValueReferences, (int*)values);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues) {
  INSTANCE
  if (count_check(c, nValueReferences, nValues) != fmi3OK) return fmi3Error;
  return (fmi3Status)ff_set_int(c, VR(valueReferences), nValueReferences, (const int*)values);
}

/* Types the model has no variables of: fine for zero value references, an error otherwise. */
#define NO_VARIABLES(NAME, TYPE, CONST)                                                              \
  fmi3Status fmi3Get##NAME(fmi3Instance instance, const fmi3ValueReference valueReferences[],         \
                           size_t nValueReferences, TYPE values[], size_t nValues) {                 \
    INSTANCE                                                                                         \
    (void)values;                                                                                    \
    (void)nValues;                                                                                   \
    return (fmi3Status)ff_no_variables(c, #NAME, VR(valueReferences), nValueReferences);            \
  }                                                                                                  \
  fmi3Status fmi3Set##NAME(fmi3Instance instance, const fmi3ValueReference valueReferences[],         \
                           size_t nValueReferences, CONST TYPE values[], size_t nValues) {           \
    INSTANCE                                                                                         \
    (void)values;                                                                                    \
    (void)nValues;                                                                                   \
    return (fmi3Status)ff_no_variables(c, #NAME, VR(valueReferences), nValueReferences);            \
  }

NO_VARIABLES(Float32, fmi3Float32, const)
NO_VARIABLES(Int8, fmi3Int8, const)
NO_VARIABLES(UInt8, fmi3UInt8, const)
NO_VARIABLES(Int16, fmi3Int16, const)
NO_VARIABLES(UInt16, fmi3UInt16, const)
NO_VARIABLES(UInt32, fmi3UInt32, const)
NO_VARIABLES(Int64, fmi3Int64, const)
NO_VARIABLES(UInt64, fmi3UInt64, const)
NO_VARIABLES(Boolean, fmi3Boolean, const)
NO_VARIABLES(String, fmi3String, const)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
  INSTANCE
  (void)valueSizes; (void)values; (void)nValues;
  return (fmi3Status)ff_no_variables(c, "Binary", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
  INSTANCE
  (void)valueSizes; (void)values; (void)nValues;
  return (fmi3Status)ff_no_variables(c, "Binary", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[]) {
  INSTANCE
  (void)values;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[]) {
  INSTANCE
  (void)values;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

/* --------------------------------------------------------------------- dependencies */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t* nDependencies) {
  INSTANCE
  (void)valueReference; (void)nDependencies;
  return (fmi3Status)ff_unsupported(c, "fmi3GetNumberOfVariableDependencies (see ModelStructure)");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
  INSTANCE
  (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
  (void)dependencyKinds; (void)nDependencies;
  return (fmi3Status)ff_unsupported(c, "fmi3GetVariableDependencies (see ModelStructure)");
}

/* ------------------------------------------------------------------------ FMU state */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState* FMUState) {
  INSTANCE
  return (fmi3Status)ff_get_state(c, (void**)FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
  INSTANCE
  return (fmi3Status)ff_set_state(c, FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState* FMUState) {
  INSTANCE
  return (fmi3Status)ff_free_state(c, (void**)FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t* size) {
  INSTANCE
  (void)FMUState;
  if (!size) return (fmi3Status)ff_log(c, FF_ERROR, "fmi3SerializedFMUStateSize: NULL size");
  *size = ff_serialized_size();
  return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
  INSTANCE
  return (fmi3Status)ff_serialize(c, FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState* FMUState) {
  INSTANCE
  return (fmi3Status)ff_deserialize(c, serializedState, size, (void**)FMUState);
}

/* ---------------------------------------------------------------------- derivatives */

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
  INSTANCE
  if (nSeed != nKnowns || nSensitivity != nUnknowns)
    return (fmi3Status)ff_log(c, FF_ERROR, "fmi3GetDirectionalDerivative: nSeed must be nKnowns, nSensitivity nUnknowns");
  return (fmi3Status)ff_directional(c, unknowns, nUnknowns, knowns, nKnowns, seed, sensitivity);
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
  INSTANCE
  if (nSeed != nUnknowns || nSensitivity != nKnowns)
    return (fmi3Status)ff_log(c, FF_ERROR, "fmi3GetAdjointDerivative: nSeed must be nUnknowns, nSensitivity nKnowns");
  return (fmi3Status)ff_adjoint(c, unknowns, nUnknowns, knowns, nKnowns, seed, sensitivity);
}

/* ------------------------------------------------------- configuration, clocks, events */

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
  INSTANCE
  return (fmi3Status)ff_unsupported(c, "fmi3EnterConfigurationMode (no structural parameters)");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
  INSTANCE
  return (fmi3Status)ff_unsupported(c, "fmi3ExitConfigurationMode (no structural parameters)");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
  INSTANCE
  (void)intervals; (void)qualifiers;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
  INSTANCE
  (void)counters; (void)resolutions; (void)qualifiers;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
  INSTANCE
  (void)shifts;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
  INSTANCE
  (void)counters; (void)resolutions;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
  INSTANCE
  (void)intervals;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
  INSTANCE
  (void)counters; (void)resolutions;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
  INSTANCE
  (void)shifts;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
  INSTANCE
  (void)counters; (void)resolutions;
  return (fmi3Status)ff_no_variables(c, "Clock", VR(valueReferences), nValueReferences);
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
  INSTANCE
  return (fmi3Status)ff_unsupported(c, "fmi3EvaluateDiscreteStates");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean* discreteStatesNeedUpdate,
                                    fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged,
                                    fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined,
                                    fmi3Float64* nextEventTime) {
  INSTANCE
  if (!ff_is_model_exchange(c)) return (fmi3Status)ff_unsupported(c, "fmi3UpdateDiscreteStates (co-simulation)");
  if (discreteStatesNeedUpdate) *discreteStatesNeedUpdate = fmi3False;
  if (terminateSimulation) *terminateSimulation = fmi3False;
  if (nominalsOfContinuousStatesChanged) *nominalsOfContinuousStatesChanged = fmi3False;
  if (valuesOfContinuousStatesChanged) *valuesOfContinuousStatesChanged = fmi3False;
  if (nextEventTimeDefined) *nextEventTimeDefined = fmi3False;
  if (nextEventTime) *nextEventTime = 0.0;
  return fmi3OK;
}

/* ------------------------------------------------------------------- model exchange */

#define ME_ONLY(what) \
  if (!ff_is_model_exchange(c)) return (fmi3Status)ff_log(c, FF_ERROR, "%s: Model Exchange instances only", what);

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
  INSTANCE
  ME_ONLY("fmi3EnterContinuousTimeMode")
  return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean* enterEventMode, fmi3Boolean* terminateSimulation) {
  INSTANCE
  (void)noSetFMUStatePriorToCurrentPoint;
  ME_ONLY("fmi3CompletedIntegratorStep")
  if (enterEventMode) *enterEventMode = fmi3False;
  if (terminateSimulation) *terminateSimulation = fmi3False;
  return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
  INSTANCE
  return (fmi3Status)ff_me_set_time(c, time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
  INSTANCE
  return (fmi3Status)ff_me_set_states(c, continuousStates, nContinuousStates);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
  INSTANCE
  return (fmi3Status)ff_me_get_derivatives(c, derivatives, nContinuousStates);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
  INSTANCE
  (void)eventIndicators;
  return nEventIndicators == 0 ? fmi3OK
                               : (fmi3Status)ff_log(c, FF_ERROR, "fmi3GetEventIndicators: the FMU has no event indicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
  INSTANCE
  return (fmi3Status)ff_me_get_states(c, continuousStates, nContinuousStates);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates) {
  INSTANCE
  return (fmi3Status)ff_me_get_nominals(c, nominals, nContinuousStates);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t* nEventIndicators) {
  INSTANCE
  if (!nEventIndicators) return (fmi3Status)ff_log(c, FF_ERROR, "fmi3GetNumberOfEventIndicators: NULL pointer");
  *nEventIndicators = 0;
  return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t* nContinuousStates) {
  INSTANCE
  if (!nContinuousStates) return (fmi3Status)ff_log(c, FF_ERROR, "fmi3GetNumberOfContinuousStates: NULL pointer");
  *nContinuousStates = ff_is_model_exchange(c) ? ff_me_n_states() : 0;
  return fmi3OK;
}

/* -------------------------------------------------------------------- co-simulation */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
  INSTANCE
  return (fmi3Status)ff_unsupported(c, "fmi3EnterStepMode (no event mode: exitInitializationMode enters step mode)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
  INSTANCE
  (void)valueReferences; (void)nValueReferences; (void)orders; (void)values; (void)nValues;
  return (fmi3Status)ff_unsupported(c, "fmi3GetOutputDerivatives (maxOutputDerivativeOrder is 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean* eventHandlingNeeded,
                      fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn, fmi3Float64* lastSuccessfulTime) {
  ff_status status;
  INSTANCE
  (void)noSetFMUStatePriorToCurrentPoint;
  status = ff_do_step(c, currentCommunicationPoint, communicationStepSize);
  if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
  if (terminateSimulation) *terminateSimulation = fmi3False;
  if (earlyReturn) *earlyReturn = fmi3False;
  if (lastSuccessfulTime) *lastSuccessfulTime = ff_time(c);
  return (fmi3Status)status;
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
  INSTANCE
  (void)clockReference; (void)activationTime;
  return (fmi3Status)ff_unsupported(c, "fmi3ActivateModelPartition (no scheduled execution)");
}
