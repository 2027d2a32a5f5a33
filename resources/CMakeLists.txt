# resources/: the application icon and the toolbar icons, compiled in by Qt's rcc (actuate.qrc;
# docs/resources.md). actuate_resources is an OBJECT library: its one object file registers the
# resources from a static initialiser, so linking it is enough (no Q_INIT_RESOURCE).
# An object library's objects go only into the targets that link it directly, and in a static
# library (actuate_gui) nothing refers to them, so the linker would drop them. The object file is
# therefore also an interface source: every target that links actuate_resources, directly or
# through a static library's PUBLIC link, links the object itself (CMake lists it once).
find_package(Qt5 5.15 REQUIRED COMPONENTS Core)
add_library(actuate_resources OBJECT actuate.qrc)
set_target_properties(actuate_resources PROPERTIES AUTORCC ON)
target_link_libraries(actuate_resources PUBLIC Qt5::Core)
target_sources(actuate_resources INTERFACE $<TARGET_OBJECTS:actuate_resources>)
