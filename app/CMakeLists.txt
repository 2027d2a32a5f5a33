# app/: entry points, wiring only.
# What both executables share (simulating the demo session into a folder).
add_library(actuate_app_common STATIC DemoSession.cpp)
target_link_libraries(actuate_app_common PUBLIC actuate_io actuate_sim PRIVATE actuate_warnings)

# SHA-256 of the inputs in process reports comes from OpenSSL's libcrypto (libssl-dev).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# app/cli/: the commands of actuate-cli, one file each.
add_executable(actuate-cli cli/cli_main.cpp cli/CliCommands.cpp cli/InspectCommand.cpp
  cli/SimulateCommand.cpp cli/DetectCommand.cpp cli/DetectionOptions.cpp cli/RegisterCommand.cpp
  cli/ProcessCommand.cpp cli/EvaluateCommand.cpp cli/RegistrationOptions.cpp cli/Sha256.cpp
  cli/SuggestCommand.cpp cli/ExploreCommand.cpp cli/SimulationSetup.cpp cli/ImportBagCommand.cpp
  cli/BatchCommand.cpp cli/BatchSummary.cpp)
target_link_libraries(actuate-cli PRIVATE actuate_app_common actuate_warnings CLI11::CLI11
  nlohmann_json::nlohmann_json OpenSSL::Crypto)
# Rendering (render, process --snapshot) needs the VTK scene library, built with the GUI layers.
if(ACTUATE_BUILD_GUI)
  target_sources(actuate-cli PRIVATE cli/RenderCommand.cpp cli/Snapshot.cpp cli/BatchPlot.cpp)
  # batch's plots: VTK's 2D charts, rendered offscreen like the snapshots.
  find_package(VTK 9 REQUIRED COMPONENTS ChartsCore ViewsContext2D RenderingContextOpenGL2)
  target_link_libraries(actuate-cli PRIVATE actuate_scene VTK::ChartsCore VTK::ViewsContext2D
    VTK::RenderingContextOpenGL2)
  vtk_module_autoinit(TARGETS actuate-cli MODULES VTK::ChartsCore VTK::ViewsContext2D
    VTK::RenderingContextOpenGL2)
  target_compile_definitions(actuate-cli PRIVATE ACTUATE_HAVE_RENDER)
endif()
install(TARGETS actuate-cli RUNTIME DESTINATION bin)

if(ACTUATE_BUILD_GUI)
  # Multimedia: hearing a trial (gui/TrialPlayer.cpp, QAudioOutput).
  find_package(Qt5 5.15 REQUIRED COMPONENTS Concurrent Multimedia)
  # The window, the document and its commands as a library, so that widget tests drive the
  # real window; the executable adds only main().
  add_library(actuate_gui STATIC gui/MainWindow.cpp gui/Document.cpp gui/Commands.cpp
    gui/Application.cpp gui/Feedback.cpp gui/SessionLoader.cpp gui/FileActions.cpp
    gui/ExportActions.cpp gui/TrialPanel.cpp gui/RegistrationPanel.cpp gui/TrialInspector.cpp gui/AnnotationPanel.cpp gui/TrialPlayer.cpp
    gui/ImportBagDialog.cpp)
  target_link_libraries(actuate_gui PUBLIC actuate_widgets actuate_app_common actuate_resources Qt5::Concurrent
    PRIVATE Qt5::Multimedia actuate_warnings nlohmann_json::nlohmann_json)
  set_target_properties(actuate_gui PROPERTIES AUTOMOC ON)
  add_executable(actuate gui/gui_main.cpp)
  target_link_libraries(actuate PRIVATE actuate_gui actuate_warnings)
  install(TARGETS actuate RUNTIME DESTINATION bin)
endif()
