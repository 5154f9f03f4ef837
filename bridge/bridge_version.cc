// Placeholder translation unit so the library exists before its first real source lands.
namespace jointsynth::bridge_internal {
int BridgeVersion() { return 1; }
}  // namespace jointsynth::bridge_internal
