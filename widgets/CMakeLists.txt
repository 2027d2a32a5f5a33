# widgets/: Qt and VTK views. Depends on io/ and model/.
find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets OpenGL)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore RenderingOpenGL2
  InteractionStyle RenderingAnnotation GUISupportQt IOImage)
file(GLOB ACTUATE_WIDGETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(actuate_widgets STATIC ${ACTUATE_WIDGETS_SOURCES})
set_target_properties(actuate_widgets PROPERTIES AUTOMOC ON)
target_link_libraries(actuate_widgets PUBLIC actuate_io Qt5::Widgets Qt5::OpenGL ${VTK_LIBRARIES}
  PRIVATE actuate_warnings)
vtk_module_autoinit(TARGETS actuate_widgets MODULES ${VTK_LIBRARIES})
