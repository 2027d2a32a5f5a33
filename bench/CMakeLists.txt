find_package(benchmark REQUIRED)
# bench_session_load: load time and peak memory of a one-hour session.
add_executable(bench_session_load bench_session_load.cpp)
target_link_libraries(bench_session_load PRIVATE actuate_io benchmark::benchmark actuate_warnings)
target_compile_definitions(bench_session_load PRIVATE
  ACTUATE_BENCH_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")

# bench_detection: spectrogram (FFTW vs OpenCV), full detection, threshold change.
add_executable(bench_detection bench_detection.cpp)
target_link_libraries(bench_detection PRIVATE actuate_model benchmark::benchmark actuate_warnings
  opencv_core PkgConfig::FFTW3F)
target_include_directories(bench_detection SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# eval_registration: every registration method side by side on the same simulated sessions.
add_executable(eval_registration eval_registration.cpp)
target_link_libraries(eval_registration PRIVATE actuate_sim actuate_warnings)

# bench_density: grid density on 1M model points against brute force.
add_executable(bench_density bench_density.cpp)
target_link_libraries(bench_density PRIVATE actuate_model benchmark::benchmark actuate_warnings)

# bench_render: offscreen frames of 100k and 1M points (needs X: run under xvfb-run).
if(ACTUATE_BUILD_GUI)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE actuate_scene actuate_sim benchmark::benchmark actuate_warnings
    ${ACTUATE_SCENE_VTK})
  vtk_module_autoinit(TARGETS bench_render MODULES ${ACTUATE_SCENE_VTK})
endif()

# bench_widgets: the timeline's and the tactile heatmap's paint and cursor-move times, on the
# widget tests' session and a long one (Qt's offscreen platform: no X needed).
if(ACTUATE_BUILD_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
  add_executable(bench_widgets bench_widgets.cpp)
  target_link_libraries(bench_widgets PRIVATE actuate_widgets actuate_sim Qt5::Test benchmark::benchmark
    actuate_warnings)
endif()

# bench_workbench: the workbench's response times on a long session (needs X: xvfb-run).
if(ACTUATE_BUILD_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
  add_executable(bench_workbench bench_workbench.cpp)
  target_link_libraries(bench_workbench PRIVATE actuate_gui Qt5::Test actuate_warnings)
  target_compile_definitions(bench_workbench PRIVATE ACTUATE_BENCH_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
endif()

# eval_transients: the paper's audio rule and the transient rule on short clicks (sim/ClickSession).
add_executable(eval_transients eval_transients.cpp)
target_link_libraries(eval_transients PRIVATE actuate_sim actuate_io actuate_warnings)

# bench_explore: the closed loop of issue 15 (suggested touches against random ones).
add_executable(bench_explore bench_explore.cpp)
target_link_libraries(bench_explore PRIVATE actuate_sim actuate_warnings)

# bench_memory: peak RSS of detection and of `actuate-cli process` on a one-hour session against
# the data it holds (issue 18).
add_executable(bench_memory bench_memory.cpp)
target_link_libraries(bench_memory PRIVATE actuate_io actuate_sim benchmark::benchmark actuate_warnings)
target_compile_definitions(bench_memory PRIVATE
  ACTUATE_BENCH_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work"
  ACTUATE_CLI="$<TARGET_FILE:actuate-cli>")
add_dependencies(bench_memory actuate-cli)
