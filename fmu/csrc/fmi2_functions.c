/* FMI 2.0 co-simulation API of the freeflyer plant FMU: a thin mapping onto ff_fmu.c. */
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "ff_fmu.h"

/* The importer's callbacks, copied at instantiation (the pointer it passed may not live on). */
typedef struct {
  fmi2CallbackFunctions cb;
} ff2_host;

/* fmi2 logger messages are printf formats: escape '%' so the text arrives as written. */
static void ff2_log(void* host, const char* instance_name, ff_status status, const char* category,
                    const char* message) {
  const fmi2CallbackFunctions* cb = &((ff2_host*)host)->cb;
  char buf[2048];
  size_t i = 0;
  if (!cb->logger) return;
  for (; *message && i + 2 < sizeof buf; ++message) {
    if (*message == '%') buf[i++] = '%';
    buf[i++] = *message;
  }
  buf[i] = '\0';
  cb->logger(cb->componentEnvironment, instance_name, (fmi2Status)status, category, buf);
}

#define INSTANCE                             \
  ff_instance* c = (ff_instance*)component; \
  if (!c) return fmi2Error;

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
  INSTANCE
  return (fmi2Status)ff_set_debug_logging(c, loggingOn, nCategories, categories);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions* functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
  ff2_host* host;
  ff_instance* c;
  const char* name = instanceName ? instanceName : "";
  (void)fmuResourceLocation;
  (void)visible;
  if (!functions || !functions->allocateMemory || !functions->freeMemory) {
    if (functions && functions->logger)
      functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                        "fmi2Instantiate: allocateMemory and freeMemory callbacks are required");
    return NULL;
  }
  if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) {
    if (functions->logger)
      functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                        "fmi2Instantiate: fmuType must be fmi2CoSimulation or fmi2ModelExchange");
    return NULL;
  }
  if (!fmuGUID || strcmp(fmuGUID, FF_INSTANTIATION_TOKEN) != 0) {
    if (functions->logger)
      functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                        "fmi2Instantiate: the GUID does not match this FMU's modelDescription.xml");
    return NULL;
  }
  host = (ff2_host*)functions->allocateMemory(1, sizeof(ff2_host));
  if (!host) return NULL;
  host->cb = *functions;
  c = ff_new(name, host, ff2_log, loggingOn, functions->allocateMemory, functions->freeMemory);
  if (!c) functions->freeMemory(host);
  else ff_set_model_exchange(c, fmuType == fmi2ModelExchange);
  return (fmi2Component)c;
}

void fmi2FreeInstance(fmi2Component component) {
  ff_instance* c = (ff_instance*)component;
  ff2_host* host;
  fmi2CallbackFreeMemory free_memory;
  if (!c) return;
  host = (ff2_host*)ff_host(c);
  free_memory = host->cb.freeMemory;
  ff_free(c);
  free_memory(host);
}

fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  INSTANCE
  (void)stopTimeDefined;
  (void)stopTime;
  return (fmi2Status)ff_setup(c, toleranceDefined, tolerance, startTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component component) {
  INSTANCE
  return (fmi2Status)ff_enter_init(c);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component component) {
  INSTANCE
  return (fmi2Status)ff_exit_init(c);
}

fmi2Status fmi2Terminate(fmi2Component component) {
  INSTANCE
  return (fmi2Status)ff_terminate(c);
}

fmi2Status fmi2Reset(fmi2Component component) {
  INSTANCE
  return (fmi2Status)ff_reset(c);
}

fmi2Status fmi2GetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  INSTANCE
  return (fmi2Status)ff_get_real(c, vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
  INSTANCE
  return (fmi2Status)ff_get_int(c, vr, nvr, value);
}

fmi2Status fmi2GetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
  INSTANCE
  (void)value;
  return (fmi2Status)ff_no_variables(c, "Boolean", vr, nvr);
}

fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
  INSTANCE
  (void)value;
  return (fmi2Status)ff_no_variables(c, "String", vr, nvr);
}

fmi2Status fmi2SetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
  INSTANCE
  return (fmi2Status)ff_set_real(c, vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
  INSTANCE
  return (fmi2Status)ff_set_int(c, vr, nvr, value);
}

fmi2Status fmi2SetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
  INSTANCE
  (void)value;
  return (fmi2Status)ff_no_variables(c, "Boolean", vr, nvr);
}

fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
  INSTANCE
  (void)value;
  return (fmi2Status)ff_no_variables(c, "String", vr, nvr);
}

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate* FMUstate) {
  INSTANCE
  return (fmi2Status)ff_get_state(c, (void**)FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate) {
  INSTANCE
  return (fmi2Status)ff_set_state(c, FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate* FMUstate) {
  INSTANCE
  return (fmi2Status)ff_free_state(c, (void**)FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t* size) {
  INSTANCE
  (void)FMUstate;
  if (!size) return (fmi2Status)ff_log(c, FF_ERROR, "fmi2SerializedFMUstateSize: NULL size");
  *size = ff_serialized_size();
  return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
  INSTANCE
  return (fmi2Status)ff_serialize(c, FMUstate, (unsigned char*)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate* FMUstate) {
  INSTANCE
  return (fmi2Status)ff_deserialize(c, (const unsigned char*)serializedState, size, (void**)FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component component, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
  INSTANCE
  return (fmi2Status)ff_directional(c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown);
}

/* ----------------------------------------------------------------------- model exchange */
/* No events: event mode and continuous-time mode are one state of the core. */

fmi2Status fmi2EnterEventMode(fmi2Component component) {
  INSTANCE
  return ff_is_model_exchange(c) ? fmi2OK : (fmi2Status)ff_log(c, FF_ERROR, "fmi2EnterEventMode: Model Exchange only");
}

fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo* eventInfo) {
  INSTANCE
  if (!ff_is_model_exchange(c)) return (fmi2Status)ff_log(c, FF_ERROR, "fmi2NewDiscreteStates: Model Exchange only");
  if (!eventInfo) return (fmi2Status)ff_log(c, FF_ERROR, "fmi2NewDiscreteStates: NULL eventInfo");
  eventInfo->newDiscreteStatesNeeded = fmi2False;
  eventInfo->terminateSimulation = fmi2False;
  eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
  eventInfo->valuesOfContinuousStatesChanged = fmi2False;
  eventInfo->nextEventTimeDefined = fmi2False;
  eventInfo->nextEventTime = 0.0;
  return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component) {
  INSTANCE
  return ff_is_model_exchange(c) ? fmi2OK
                                 : (fmi2Status)ff_log(c, FF_ERROR, "fmi2EnterContinuousTimeMode: Model Exchange only");
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component component, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean* enterEventMode, fmi2Boolean* terminateSimulation) {
  INSTANCE
  (void)noSetFMUStatePriorToCurrentPoint;
  if (enterEventMode) *enterEventMode = fmi2False;
  if (terminateSimulation) *terminateSimulation = fmi2False;
  return ff_is_model_exchange(c) ? fmi2OK
                                 : (fmi2Status)ff_log(c, FF_ERROR, "fmi2CompletedIntegratorStep: Model Exchange only");
}

fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time) {
  INSTANCE
  return (fmi2Status)ff_me_set_time(c, time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx) {
  INSTANCE
  return (fmi2Status)ff_me_set_states(c, x, nx);
}

fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real derivatives[], size_t nx) {
  INSTANCE
  return (fmi2Status)ff_me_get_derivatives(c, derivatives, nx);
}

fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real eventIndicators[], size_t ni) {
  INSTANCE
  (void)eventIndicators;
  return ni == 0 ? fmi2OK : (fmi2Status)ff_log(c, FF_ERROR, "fmi2GetEventIndicators: the FMU has no event indicators");
}

fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx) {
  INSTANCE
  return (fmi2Status)ff_me_get_states(c, x, nx);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component, fmi2Real x_nominal[], size_t nx) {
  INSTANCE
  return (fmi2Status)ff_me_get_nominals(c, x_nominal, nx);
}

/* ------------------------------------------------------------------------ co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
  INSTANCE
  (void)vr; (void)nvr; (void)order; (void)value;
  return (fmi2Status)ff_unsupported(c, "fmi2SetRealInputDerivatives (canInterpolateInputs is false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
  INSTANCE
  (void)vr; (void)nvr; (void)order; (void)value;
  return (fmi2Status)ff_unsupported(c, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0)");
}

fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
  INSTANCE
  (void)noSetFMUStatePriorToCurrentPoint;
  return (fmi2Status)ff_do_step(c, currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component component) {
  INSTANCE
  return (fmi2Status)ff_unsupported(c, "fmi2CancelStep (doStep is synchronous)");
}

fmi2Status fmi2GetStatus(fmi2Component component, const fmi2StatusKind s, fmi2Status* value) {
  INSTANCE
  (void)s; (void)value;
  return (fmi2Status)ff_unsupported(c, "fmi2GetStatus (doStep is synchronous)");
}

fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s, fmi2Real* value) {
  INSTANCE
  if (s != fmi2LastSuccessfulTime || !value)
    return (fmi2Status)ff_unsupported(c, "fmi2GetRealStatus other than fmi2LastSuccessfulTime");
  *value = ff_time(c);
  return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component component, const fmi2StatusKind s, fmi2Integer* value) {
  INSTANCE
  (void)s; (void)value;
  return (fmi2Status)ff_unsupported(c, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s, fmi2Boolean* value) {
  INSTANCE
  if (s != fmi2Terminated || !value) return (fmi2Status)ff_unsupported(c, "fmi2GetBooleanStatus other than fmi2Terminated");
  *value = fmi2False;
  return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component component, const fmi2StatusKind s, fmi2String* value) {
  INSTANCE
  (void)s; (void)value;
  return (fmi2Status)ff_unsupported(c, "fmi2GetStringStatus");
}
