# widgets/: VTK scenes and Qt views. Depends on io/ and model/.
# actuate_scene: the scene builder and the offscreen renderer, VTK without Qt, so that the CLI
# and the tests render exactly what the workbench shows without linking Qt.
# actuate_widgets: the Qt views on top of it.
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersSources RenderingCore
  RenderingOpenGL2 RenderingAnnotation RenderingFreeType InteractionStyle IOImage)
set(ACTUATE_SCENE_VTK VTK::CommonCore VTK::CommonDataModel VTK::FiltersSources VTK::RenderingCore
  VTK::RenderingOpenGL2 VTK::RenderingAnnotation VTK::RenderingFreeType VTK::InteractionStyle
  VTK::IOImage)
set(ACTUATE_SCENE_VTK ${ACTUATE_SCENE_VTK} PARENT_SCOPE)  # for the benchmarks
set(ACTUATE_SCENE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/Scene.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/OffscreenRenderer.cpp ${CMAKE_CURRENT_SOURCE_DIR}/XDisplay.cpp)
add_library(actuate_scene STATIC ${ACTUATE_SCENE_SOURCES})
find_package(X11 REQUIRED)  # to check the display before VTK, which aborts without one
target_link_libraries(actuate_scene PUBLIC actuate_io PRIVATE actuate_warnings ${ACTUATE_SCENE_VTK}
  X11::X11)
# VTK's factories (OpenGL render window, FreeType text) register through autoinit; every
# executable that links the scene gets them.
vtk_module_autoinit(TARGETS actuate_scene MODULES ${ACTUATE_SCENE_VTK})

find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets OpenGL)
find_package(VTK 9 REQUIRED COMPONENTS GUISupportQt InteractionWidgets)
file(GLOB ACTUATE_WIDGETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM ACTUATE_WIDGETS_SOURCES ${ACTUATE_SCENE_SOURCES})
add_library(actuate_widgets STATIC ${ACTUATE_WIDGETS_SOURCES})
set_target_properties(actuate_widgets PROPERTIES AUTOMOC ON)
target_link_libraries(actuate_widgets PUBLIC actuate_scene Qt5::Widgets Qt5::OpenGL
  VTK::GUISupportQt VTK::InteractionWidgets ${ACTUATE_SCENE_VTK} PRIVATE actuate_warnings)
vtk_module_autoinit(TARGETS actuate_widgets MODULES VTK::GUISupportQt VTK::InteractionWidgets
  ${ACTUATE_SCENE_VTK})
