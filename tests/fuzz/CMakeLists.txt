# Fuzz targets for every reader of untrusted input (docs/fuzzing.md).
#
# Always: fuzz_replay_<target>, the target linked with ReplayMain.cpp, and a CTest test per
# target that replays the seeds (written by fuzz_make_seeds from the simulator's output) and the
# crash regressions in regressions/<target>/. With -DACTUATE_BUILD_FUZZ=ON (the fuzz preset,
# clang): fuzz_<target>, linked with libFuzzer; tests/fuzz/run-fuzzers.sh runs them.
add_library(actuate_fuzz_support STATIC FuzzSupport.cpp)
# librosbag's writer makes fuzz_rosbag's seeds.
target_link_libraries(actuate_fuzz_support PUBLIC actuate_io actuate_sim PRIVATE actuate_warnings
  actuate_rosbag_storage)

add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE actuate_fuzz_support actuate_warnings)

set(ACTUATE_FUZZ_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_test(NAME fuzz.seeds COMMAND fuzz_make_seeds ${ACTUATE_FUZZ_SEEDS})
set_tests_properties(fuzz.seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)

set(ACTUATE_FUZZ_TARGETS)
# actuate_fuzz_target(NAME SOURCE [DEFINITIONS d...])
function(actuate_fuzz_target name source)
  cmake_parse_arguments(F "" "" "DEFINITIONS" ${ARGN})
  add_executable(fuzz_replay_${name} ${source} ReplayMain.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE actuate_fuzz_support actuate_warnings)
  target_compile_definitions(fuzz_replay_${name} PRIVATE ${F_DEFINITIONS})
  add_test(NAME fuzz.${name}.replay
    COMMAND fuzz_replay_${name} ${ACTUATE_FUZZ_SEEDS}/${name}
            --if-present ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set_tests_properties(fuzz.${name}.replay PROPERTIES FIXTURES_REQUIRED fuzz_seeds LABELS fuzz)
  if(ACTUATE_BUILD_FUZZ)
    add_executable(fuzz_${name} ${source})
    target_link_libraries(fuzz_${name} PRIVATE actuate_fuzz_support actuate_warnings)
    target_compile_definitions(fuzz_${name} PRIVATE ${F_DEFINITIONS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all fuzz_${name})
  endif()
endfunction()

if(ACTUATE_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ACTUATE_BUILD_FUZZ needs clang (libFuzzer): use the fuzz preset")
  endif()
  add_custom_target(fuzz_all DEPENDS fuzz_make_seeds)
endif()

actuate_fuzz_target(session_json fuzz_session.cpp DEFINITIONS ACTUATE_FUZZ_SESSION_FILE="session.json")
actuate_fuzz_target(tactile_csv fuzz_session.cpp DEFINITIONS ACTUATE_FUZZ_SESSION_FILE="tactile.csv")
actuate_fuzz_target(poses_csv fuzz_session.cpp DEFINITIONS ACTUATE_FUZZ_SESSION_FILE="poses.csv")
actuate_fuzz_target(trials_csv fuzz_session.cpp DEFINITIONS ACTUATE_FUZZ_SESSION_FILE="trials.csv")
actuate_fuzz_target(wav fuzz_wav.cpp)
actuate_fuzz_target(project fuzz_project.cpp)
actuate_fuzz_target(ply fuzz_cloud.cpp DEFINITIONS ACTUATE_FUZZ_EXTENSION="ply")
actuate_fuzz_target(pcd fuzz_cloud.cpp DEFINITIONS ACTUATE_FUZZ_EXTENSION="pcd")
actuate_fuzz_target(mesh fuzz_mesh.cpp)
actuate_fuzz_target(ground_truth fuzz_session.cpp DEFINITIONS ACTUATE_FUZZ_SESSION_FILE="ground_truth.json")
actuate_fuzz_target(camera fuzz_camera.cpp)
actuate_fuzz_target(result_ply fuzz_result_ply.cpp)
actuate_fuzz_target(annotations fuzz_annotations.cpp)
actuate_fuzz_target(rosbag fuzz_rosbag.cpp)
