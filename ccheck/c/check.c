/* Checks the exported fmi2 functions against the official FMI 2.0 headers, then runs a
   short session through a real variadic logger.

   Compiled by ccheck/tests/c_check.rs with -std=c99 -Wall -Wextra -Werror -pedantic
   -Wconversion -Wstrict-prototypes -Wmissing-prototypes:
   - fmi2Functions.h (official) and fmi2_exports.h (cbindgen, from fmi2-cs/src/shims.rs)
     both declare every function: a differing signature is a "conflicting types" error;
   - every function is assigned to a variable of the standard fmi2XxxTYPE pointer type.

   Usage: check GUID  (value references: command.position = 1, user.position = 10). */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi2_exports.h"

fmi2GetTypesPlatformTYPE *const check_GetTypesPlatform = fmi2GetTypesPlatform;
fmi2GetVersionTYPE *const check_GetVersion = fmi2GetVersion;
fmi2SetDebugLoggingTYPE *const check_SetDebugLogging = fmi2SetDebugLogging;
fmi2InstantiateTYPE *const check_Instantiate = fmi2Instantiate;
fmi2FreeInstanceTYPE *const check_FreeInstance = fmi2FreeInstance;
fmi2SetupExperimentTYPE *const check_SetupExperiment = fmi2SetupExperiment;
fmi2EnterInitializationModeTYPE *const check_EnterInitializationMode = fmi2EnterInitializationMode;
fmi2ExitInitializationModeTYPE *const check_ExitInitializationMode = fmi2ExitInitializationMode;
fmi2TerminateTYPE *const check_Terminate = fmi2Terminate;
fmi2ResetTYPE *const check_Reset = fmi2Reset;
fmi2GetRealTYPE *const check_GetReal = fmi2GetReal;
fmi2GetIntegerTYPE *const check_GetInteger = fmi2GetInteger;
fmi2GetBooleanTYPE *const check_GetBoolean = fmi2GetBoolean;
fmi2GetStringTYPE *const check_GetString = fmi2GetString;
fmi2SetRealTYPE *const check_SetReal = fmi2SetReal;
fmi2SetIntegerTYPE *const check_SetInteger = fmi2SetInteger;
fmi2SetBooleanTYPE *const check_SetBoolean = fmi2SetBoolean;
fmi2SetStringTYPE *const check_SetString = fmi2SetString;
fmi2GetFMUstateTYPE *const check_GetFMUstate = fmi2GetFMUstate;
fmi2SetFMUstateTYPE *const check_SetFMUstate = fmi2SetFMUstate;
fmi2FreeFMUstateTYPE *const check_FreeFMUstate = fmi2FreeFMUstate;
fmi2SerializedFMUstateSizeTYPE *const check_SerializedFMUstateSize = fmi2SerializedFMUstateSize;
fmi2SerializeFMUstateTYPE *const check_SerializeFMUstate = fmi2SerializeFMUstate;
fmi2DeSerializeFMUstateTYPE *const check_DeSerializeFMUstate = fmi2DeSerializeFMUstate;
fmi2GetDirectionalDerivativeTYPE *const check_GetDirectionalDerivative = fmi2GetDirectionalDerivative;
fmi2SetRealInputDerivativesTYPE *const check_SetRealInputDerivatives = fmi2SetRealInputDerivatives;
fmi2GetRealOutputDerivativesTYPE *const check_GetRealOutputDerivatives = fmi2GetRealOutputDerivatives;
fmi2DoStepTYPE *const check_DoStep = fmi2DoStep;
fmi2CancelStepTYPE *const check_CancelStep = fmi2CancelStep;
fmi2GetStatusTYPE *const check_GetStatus = fmi2GetStatus;
fmi2GetRealStatusTYPE *const check_GetRealStatus = fmi2GetRealStatus;
fmi2GetIntegerStatusTYPE *const check_GetIntegerStatus = fmi2GetIntegerStatus;
fmi2GetBooleanStatusTYPE *const check_GetBooleanStatus = fmi2GetBooleanStatus;
fmi2GetStringStatusTYPE *const check_GetStringStatus = fmi2GetStringStatus;

static char last_message[4096];
static int n_messages;

/* A real variadic logger, formatting as an importer would. */
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    va_start(args, message);
    vsnprintf(last_message, sizeof last_message, message, args);
    va_end(args);
    n_messages++;
    printf("[%s] %d %s: %s\n", name, (int)status, category, last_message);
}

#define CHECK(cond)                                                      \
    do {                                                                 \
        if (!(cond)) {                                                   \
            fprintf(stderr, "check failed at line %d: %s\n", __LINE__, #cond); \
            return 1;                                                    \
        }                                                                \
    } while (0)

int main(int argc, char **argv) {
    fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, NULL};
    const fmi2ValueReference cmd = 1, pos = 10;
    const char *unknown = "no%s%n%dsuch";
    fmi2Real v, y = 0.0, nan_value = NAN;
    fmi2Component c;
    int i;

    /* argv[1]: the GUID; argv[2], for an FMU that reads files: its resources folder's URI */
    const char *resources = argc == 3 ? argv[2] : "";
    CHECK(argc == 2 || argc == 3);
    CHECK(strcmp(fmi2GetVersion(), "2.0") == 0);
    CHECK(strcmp(fmi2GetTypesPlatform(), "default") == 0);
    CHECK(fmi2Instantiate("c", fmi2CoSimulation, "{not-the-guid}", "", &cb, fmi2False, fmi2False) == NULL);
    CHECK(strstr(last_message, "does not match") != NULL);

    c = fmi2Instantiate("c", fmi2CoSimulation, argv[1], resources, &cb, fmi2False, fmi2False);
    CHECK(c != NULL);
    /* A '%' in a message reaches the logger as text. */
    CHECK(fmi2SetDebugLogging(c, fmi2True, 1, &unknown) == fmi2Error);
    CHECK(strstr(last_message, "no%s%n%dsuch") != NULL);
    CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK);
    CHECK(fmi2EnterInitializationMode(c) == fmi2OK);
    CHECK(fmi2ExitInitializationMode(c) == fmi2OK);
    CHECK(fmi2SetReal(c, &cmd, 1, &nan_value) == fmi2Error);
    v = 0.004;
    CHECK(fmi2SetReal(c, &cmd, 1, &v) == fmi2OK);
    for (i = 0; i < 300; i++) {
        CHECK(fmi2DoStep(c, i * 1e-4, 1e-4, fmi2True) == fmi2OK);
    }
    CHECK(fmi2GetReal(c, &pos, 1, &y) == fmi2OK);
    CHECK(isfinite(y));
    CHECK(fmi2Terminate(c) == fmi2OK);
    fmi2FreeInstance(c);
    printf("C check OK: user.position = %g after 30 ms, %d log messages\n", y, n_messages);
    return 0;
}
