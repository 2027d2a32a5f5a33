# app/: entry points, wiring only.
# What both executables share (simulating the demo session into a folder).
add_library(actuate_app_common STATIC DemoSession.cpp)
target_link_libraries(actuate_app_common PUBLIC actuate_io PRIVATE actuate_warnings)

# SHA-256 of the inputs in process reports comes from OpenSSL's libcrypto (libssl-dev).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_executable(actuate-cli cli_main.cpp CliCommands.cpp InspectCommand.cpp SimulateCommand.cpp
  DetectCommand.cpp DetectionOptions.cpp RegisterCommand.cpp ProcessCommand.cpp EvaluateCommand.cpp
  RegistrationOptions.cpp Sha256.cpp)
target_link_libraries(actuate-cli PRIVATE actuate_app_common actuate_warnings CLI11::CLI11
  nlohmann_json::nlohmann_json OpenSSL::Crypto)
# Rendering (render, process --snapshot) needs the VTK scene library, built with the GUI layers.
if(ACTUATE_BUILD_GUI)
  target_sources(actuate-cli PRIVATE RenderCommand.cpp Snapshot.cpp)
  target_link_libraries(actuate-cli PRIVATE actuate_scene)
  target_compile_definitions(actuate-cli PRIVATE ACTUATE_HAVE_RENDER)
endif()
install(TARGETS actuate-cli RUNTIME DESTINATION bin)

if(ACTUATE_BUILD_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Concurrent)
  # The window, the document and its commands as a library, so that widget tests drive the
  # real window; the executable adds only main().
  add_library(actuate_gui STATIC MainWindow.cpp Document.cpp Commands.cpp)
  target_link_libraries(actuate_gui PUBLIC actuate_widgets actuate_app_common Qt5::Concurrent
    PRIVATE actuate_warnings)
  set_target_properties(actuate_gui PROPERTIES AUTOMOC ON)
  add_executable(actuate gui_main.cpp)
  target_link_libraries(actuate PRIVATE actuate_gui actuate_warnings)
  install(TARGETS actuate RUNTIME DESTINATION bin)
endif()
