// A static library that only passes actuate_resources on (PUBLIC), as actuate_gui does; see
// tests/resources/CMakeLists.txt. Nothing in it refers to the resources.
namespace actuate::testing {
int resourcesArchiveMarker() { return 0; }
}  // namespace actuate::testing
