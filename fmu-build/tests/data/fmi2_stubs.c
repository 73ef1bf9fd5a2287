/* The 34 FMI 2.0 Co-Simulation function names as empty functions, plus one data symbol and
 * one local function that a reader of exports must leave out: the source of
 * fmi2_stubs.dylib (see README.md beside it). */
#define STUB(name) void name(void) {}
STUB(fmi2GetTypesPlatform) STUB(fmi2GetVersion) STUB(fmi2SetDebugLogging)
STUB(fmi2Instantiate) STUB(fmi2FreeInstance) STUB(fmi2SetupExperiment)
STUB(fmi2EnterInitializationMode) STUB(fmi2ExitInitializationMode) STUB(fmi2Terminate)
STUB(fmi2Reset) STUB(fmi2GetReal) STUB(fmi2GetInteger) STUB(fmi2GetBoolean)
STUB(fmi2GetString) STUB(fmi2SetReal) STUB(fmi2SetInteger) STUB(fmi2SetBoolean)
STUB(fmi2SetString) STUB(fmi2GetFMUstate) STUB(fmi2SetFMUstate) STUB(fmi2FreeFMUstate)
STUB(fmi2SerializedFMUstateSize) STUB(fmi2SerializeFMUstate) STUB(fmi2DeSerializeFMUstate)
STUB(fmi2GetDirectionalDerivative) STUB(fmi2SetRealInputDerivatives)
STUB(fmi2GetRealOutputDerivatives) STUB(fmi2DoStep) STUB(fmi2CancelStep) STUB(fmi2GetStatus)
STUB(fmi2GetRealStatus) STUB(fmi2GetIntegerStatus) STUB(fmi2GetBooleanStatus)
STUB(fmi2GetStringStatus)
int fmi2DataNotAFunction = 1;
static void fmi2Hidden(void) {}
void (*keep_hidden)(void) = fmi2Hidden;
