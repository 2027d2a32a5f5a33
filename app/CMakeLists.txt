# app/: entry points, wiring only.
add_executable(actuate-cli cli_main.cpp CliCommands.cpp InspectCommand.cpp SimulateCommand.cpp)
target_link_libraries(actuate-cli PRIVATE actuate_io actuate_warnings CLI11::CLI11
  nlohmann_json::nlohmann_json)
install(TARGETS actuate-cli RUNTIME DESTINATION bin)

if(ACTUATE_BUILD_GUI)
  add_executable(actuate gui_main.cpp MainWindow.cpp)
  target_link_libraries(actuate PRIVATE actuate_widgets actuate_io actuate_warnings)
  set_target_properties(actuate PROPERTIES AUTOMOC ON)
  install(TARGETS actuate RUNTIME DESTINATION bin)
endif()
