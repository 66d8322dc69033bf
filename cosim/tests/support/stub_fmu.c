/* A stub FMI 2.0 co-simulation binary for the importer's tests: it exports the 34 functions
 * (fmi2DoStep is left out when OMIT_DO_STEP is defined, and returns DO_STEP_STATUS when that is
 * defined), accepts only the GUID "{stub-guid}" and logs the reason when it refuses to
 * instantiate; with MARKER_PATH defined, loading it creates that file. No model behind it. */
#include <stddef.h>
#include <string.h>

typedef void (*logger_t)(void *env, const char *instance, int status, const char *category,
                         const char *message, ...);
typedef struct {
    logger_t logger;
    void *allocate;
    void *free;
    void *step_finished;
    void *environment;
} callbacks_t;

static int the_instance;

const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }

void *fmi2Instantiate(const char *name, int type, const char *guid, const char *resources,
                      const callbacks_t *callbacks, int visible, int logging_on) {
    (void)type; (void)resources; (void)visible; (void)logging_on;
    if (guid == NULL || strcmp(guid, "{stub-guid}") != 0) {
        if (callbacks != NULL && callbacks->logger != NULL) {
            callbacks->logger(callbacks->environment, name, 3, "logStatusError", "%s",
                              "GUID mismatch: this binary is {stub-guid}");
        }
        return NULL;
    }
    return &the_instance;
}

#define OK_FUNCTION(name) int name(void) { return 0; }
OK_FUNCTION(fmi2SetDebugLogging)
void fmi2FreeInstance(void *c) { (void)c; }
OK_FUNCTION(fmi2SetupExperiment)
OK_FUNCTION(fmi2EnterInitializationMode)
OK_FUNCTION(fmi2ExitInitializationMode)
OK_FUNCTION(fmi2Terminate)
OK_FUNCTION(fmi2Reset)
OK_FUNCTION(fmi2GetReal)
OK_FUNCTION(fmi2GetInteger)
OK_FUNCTION(fmi2GetBoolean)
OK_FUNCTION(fmi2GetString)
OK_FUNCTION(fmi2SetReal)
OK_FUNCTION(fmi2SetInteger)
OK_FUNCTION(fmi2SetBoolean)
OK_FUNCTION(fmi2SetString)
OK_FUNCTION(fmi2GetFMUstate)
OK_FUNCTION(fmi2SetFMUstate)
OK_FUNCTION(fmi2FreeFMUstate)
OK_FUNCTION(fmi2SerializedFMUstateSize)
OK_FUNCTION(fmi2SerializeFMUstate)
OK_FUNCTION(fmi2DeSerializeFMUstate)
OK_FUNCTION(fmi2GetDirectionalDerivative)
OK_FUNCTION(fmi2SetRealInputDerivatives)
OK_FUNCTION(fmi2GetRealOutputDerivatives)
#ifndef OMIT_DO_STEP
#ifdef DO_STEP_STATUS
int fmi2DoStep(void) { return DO_STEP_STATUS; }
#else
OK_FUNCTION(fmi2DoStep)
#endif
#endif

#ifdef MARKER_PATH
#include <stdio.h>
/* Proves whether the library was loaded at all: its constructor leaves a file behind. */
__attribute__((constructor)) static void leave_marker(void) {
    FILE *f = fopen(MARKER_PATH, "w");
    if (f != NULL) fclose(f);
}
#endif
OK_FUNCTION(fmi2CancelStep)
OK_FUNCTION(fmi2GetStatus)
OK_FUNCTION(fmi2GetRealStatus)
OK_FUNCTION(fmi2GetIntegerStatus)
OK_FUNCTION(fmi2GetBooleanStatus)
OK_FUNCTION(fmi2GetStringStatus)
