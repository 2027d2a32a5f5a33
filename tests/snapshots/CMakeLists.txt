# tests/snapshots/: image snapshot tests of the offscreen renderer, and what they stand on
# (docs/testing.md):
#   actuate_image_compare   SSIM of two images (mean, worst 16x16 tile) and a difference image
#   snapshot_check          runs a render command, compares its PNG with the committed baseline
#   actuate_add_snapshot_fixture, actuate_add_snapshot_test   one CMake line per fixture, per test
#   update-snapshots        copies the outputs of failed snapshots over their baselines
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(actuate_image_compare STATIC ImageCompare.cpp)
target_include_directories(actuate_image_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(actuate_image_compare SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(actuate_image_compare PUBLIC opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs actuate_warnings)

add_executable(snapshot_check snapshot_check.cpp)
target_link_libraries(snapshot_check PRIVATE actuate_image_compare actuate_warnings)

# A synthetic picture that looks like a render (discs on a gradient), and a stand-in renderer that
# draws it: the comparison and the CMake functions are tested on them, not on the real renderer.
add_library(actuate_snapshot_scene STATIC SyntheticScene.cpp)
target_link_libraries(actuate_snapshot_scene PUBLIC actuate_image_compare
  PRIVATE opencv_imgproc actuate_warnings)
add_executable(snapshot_fake_render snapshot_fake_render.cpp)
target_link_libraries(snapshot_fake_render PRIVATE actuate_snapshot_scene actuate_warnings)

actuate_add_gtest(test_image_compare SOURCES SnapshotTestSupport.cpp test_image_compare.cpp
  test_snapshot_check.cpp
  LIBS actuate_snapshot_scene actuate_image_compare opencv_imgproc)
target_compile_definitions(test_image_compare PRIVATE
  ACTUATE_SNAPSHOT_CHECK="$<TARGET_FILE:snapshot_check>"
  ACTUATE_CMAKE_COMMAND="${CMAKE_COMMAND}")
add_dependencies(test_image_compare snapshot_check)

# ---------------------------------------------------------------------------------------------
# The functions. Paths: baselines in ${CMAKE_CURRENT_SOURCE_DIR}/baselines/<name>.png (committed),
# outputs, difference images and failure markers in ${CMAKE_CURRENT_BINARY_DIR}/output/, fixture
# folders in ${CMAKE_CURRENT_BINARY_DIR}/fixtures/<fixture>/.
#
# Placeholders, replaced in fixture commands, snapshot ARGS and BASELINE_DIR:
#   @FIXTURE_DIR@      the folder of the fixture (of the test's FIXTURE, in a snapshot test)
#   @SOURCE_DIR@       the source tree's root
#   @TEST_DATA_DIR@    tests/data
#   @SHARED_DATA_DIR@  ACTUATE_SHARED_DATA_DIR (third-party data)
# ---------------------------------------------------------------------------------------------

# The real renderer is `actuate-cli render`, which draws through VTK: only with the GUI layers.
if(TARGET actuate-cli AND ACTUATE_BUILD_GUI)
  set(ACTUATE_SNAPSHOT_CAN_RENDER ON)
else()
  set(ACTUATE_SNAPSHOT_CAN_RENDER OFF)
  message(STATUS "Snapshot tests: off (they need actuate-cli and ACTUATE_BUILD_GUI)")
endif()
set(ACTUATE_SNAPSHOT_BASELINE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/baselines)
set(ACTUATE_SNAPSHOT_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/output)
set(ACTUATE_SNAPSHOT_FIXTURE_ROOT ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
# One line per snapshot test that owns a committed baseline: name, output, baseline (tab-separated);
# update-baselines.sh reads it. Tests declared WILL_FAIL, and the self-tests, are not listed.
set(ACTUATE_SNAPSHOT_MANIFEST ${CMAKE_CURRENT_BINARY_DIR}/snapshots.manifest)
file(WRITE ${ACTUATE_SNAPSHOT_MANIFEST}
  "# snapshot test\toutput\tbaseline (tests/snapshots/CMakeLists.txt; read by update-baselines.sh)\n")

function(_actuate_snapshot_expand out_var fixture_dir)
  set(result "")
  foreach(arg IN LISTS ARGN)
    string(REPLACE "@FIXTURE_DIR@" "${fixture_dir}" arg "${arg}")
    string(REPLACE "@SOURCE_DIR@" "${CMAKE_SOURCE_DIR}" arg "${arg}")
    string(REPLACE "@TEST_DATA_DIR@" "${CMAKE_SOURCE_DIR}/tests/data" arg "${arg}")
    string(REPLACE "@SHARED_DATA_DIR@" "${ACTUATE_SHARED_DATA_DIR}" arg "${arg}")
    if(arg MATCHES "@[A-Z_]+@")
      message(FATAL_ERROR "Snapshot test: unknown placeholder ${CMAKE_MATCH_0} in '${arg}' "
        "(known: @FIXTURE_DIR@ @SOURCE_DIR@ @TEST_DATA_DIR@ @SHARED_DATA_DIR@)")
    endif()
    list(APPEND result "${arg}")
  endforeach()
  set(${out_var} "${result}" PARENT_SCOPE)
endfunction()

function(_actuate_snapshot_check_ssim what value)
  if(NOT value MATCHES "^(0?\\.[0-9]+|1|1\\.0*)$" OR value EQUAL 0)
    message(FATAL_ERROR "Snapshot test: ${what} must be an SSIM in (0, 1], got '${value}'")
  endif()
endfunction()

# actuate_add_snapshot_fixture(NAME <fixture> COMMANDS "<args>" ["<args>" ...]
#                              [PROGRAM <executable>])
#
# The data that snapshot tests render, made by running PROGRAM (default: actuate-cli) once per
# COMMANDS entry, in order, into the folder @FIXTURE_DIR@. Each entry is one command line of
# arguments (split as a POSIX shell would; quote paths with spaces), e.g.
#   actuate_add_snapshot_fixture(NAME drill COMMANDS
#     "simulate --object drill --trials 30 --seed 2 --quiet --out @FIXTURE_DIR@/session"
#     "process @FIXTURE_DIR@/session --quiet --out @FIXTURE_DIR@/result")
# Each step is a CTest test, snapshot.fixture.<fixture>.<k>-<first word> after a step 0 that
# empties the folder; all are FIXTURES_SETUP of <fixture>, and each requires the one before it (an
# internal fixture <fixture>.step<k-1>), so they run in order and a failed step skips the rest and
# every test that needs the fixture. `ctest -R snapshot.NAME` brings the steps in by itself. The
# commands create their own output folders (actuate-cli's --out does).
function(actuate_add_snapshot_fixture)
  cmake_parse_arguments(PARSE_ARGV 0 F "" "NAME;PROGRAM" "COMMANDS")
  if(F_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "actuate_add_snapshot_fixture: unexpected '${F_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT F_NAME MATCHES "^[A-Za-z0-9_.-]+$")
    message(FATAL_ERROR "actuate_add_snapshot_fixture: NAME must be letters, digits, '_.-'")
  endif()
  if(NOT F_COMMANDS)
    message(FATAL_ERROR "actuate_add_snapshot_fixture(${F_NAME}): no COMMANDS")
  endif()
  get_property(declared GLOBAL PROPERTY ACTUATE_SNAPSHOT_FIXTURE_${F_NAME} SET)
  if(declared)
    message(FATAL_ERROR "actuate_add_snapshot_fixture: fixture ${F_NAME} is declared twice")
  endif()
  if(NOT F_PROGRAM)
    if(NOT ACTUATE_SNAPSHOT_CAN_RENDER)
      return()
    endif()
    set(F_PROGRAM $<TARGET_FILE:actuate-cli>)
  endif()

  set(dir ${ACTUATE_SNAPSHOT_FIXTURE_ROOT}/${F_NAME})
  set_property(GLOBAL PROPERTY ACTUATE_SNAPSHOT_FIXTURE_${F_NAME} ${dir})
  set(step 0)
  set(test snapshot.fixture.${F_NAME}.0-clean)
  add_test(NAME ${test} COMMAND ${CMAKE_COMMAND} -E rm -rf ${dir})
  set_tests_properties(${test} PROPERTIES
    FIXTURES_SETUP "${F_NAME};${F_NAME}.step0" LABELS snapshot)
  foreach(command IN LISTS F_COMMANDS)
    separate_arguments(words UNIX_COMMAND "${command}")
    if(NOT words)
      message(FATAL_ERROR "actuate_add_snapshot_fixture(${F_NAME}): an empty command")
    endif()
    _actuate_snapshot_expand(words ${dir} ${words})
    list(GET words 0 verb)
    string(MAKE_C_IDENTIFIER "${verb}" verb)
    math(EXPR next "${step} + 1")
    set(test snapshot.fixture.${F_NAME}.${next}-${verb})
    add_test(NAME ${test} COMMAND ${F_PROGRAM} ${words})
    set_tests_properties(${test} PROPERTIES
      FIXTURES_SETUP "${F_NAME};${F_NAME}.step${next}"
      FIXTURES_REQUIRED ${F_NAME}.step${step}
      LABELS snapshot)
    set(step ${next})
  endforeach()
endfunction()

# actuate_add_snapshot_test(NAME <name> FIXTURE <fixture> ARGS <render arguments>...
#                           [THRESHOLD <mean SSIM, default 0.97>]
#                           [TILE_THRESHOLD <worst 16x16 tile SSIM, default 0.90>]
#                           [BASELINE <name of another test's baseline>] [WILL_FAIL]
#                           [RENDERER <executable>] [BASELINE_DIR <folder>] [LABELS <labels>...])
#
# Adds the CTest test snapshot.<name>: snapshot_check runs
#   <RENDERER, default actuate-cli> render <ARGS> --out output/<name>.png
# and compares the PNG with baselines/<BASELINE, default name>.png. ARGS go to the renderer one
# list element per argument, placeholders replaced. FIXTURES_REQUIRED <fixture>; LABELS
# "snapshot;xvfb".
#
# WILL_FAIL is for the tests that prove a changed scene is rejected (a scene with one thing
# changed, against the unchanged scene's BASELINE): the test passes only when the images were
# compared and found different. It is not CTest's WILL_FAIL, which would also count a crashed
# renderer or a missing baseline as the expected failure; snapshot_check --expect-mismatch does
# it. Such a test owns no baseline, so update-snapshots never touches one for it.
#
# RENDERER, BASELINE_DIR and LABELS are for the infrastructure's own self-tests below; a test
# with BASELINE_DIR is not listed for update-snapshots either.
function(actuate_add_snapshot_test)
  cmake_parse_arguments(PARSE_ARGV 0 S "WILL_FAIL"
    "NAME;FIXTURE;THRESHOLD;TILE_THRESHOLD;BASELINE;RENDERER;BASELINE_DIR" "ARGS;LABELS")
  if(S_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "actuate_add_snapshot_test: unexpected '${S_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT S_NAME MATCHES "^[A-Za-z0-9_.-]+$")
    message(FATAL_ERROR "actuate_add_snapshot_test: NAME must be letters, digits, '_.-'")
  endif()
  if(NOT S_FIXTURE)
    message(FATAL_ERROR "actuate_add_snapshot_test(${S_NAME}): FIXTURE is required")
  endif()
  if("--out" IN_LIST S_ARGS)
    message(FATAL_ERROR "actuate_add_snapshot_test(${S_NAME}): ARGS must not give --out")
  endif()
  if(NOT DEFINED S_THRESHOLD)
    set(S_THRESHOLD 0.97)
  endif()
  if(NOT DEFINED S_TILE_THRESHOLD)
    set(S_TILE_THRESHOLD 0.90)
  endif()
  _actuate_snapshot_check_ssim("${S_NAME}: THRESHOLD" "${S_THRESHOLD}")
  _actuate_snapshot_check_ssim("${S_NAME}: TILE_THRESHOLD" "${S_TILE_THRESHOLD}")
  if(NOT S_RENDERER)
    if(NOT ACTUATE_SNAPSHOT_CAN_RENDER)
      return()
    endif()
    set(S_RENDERER $<TARGET_FILE:actuate-cli>)
  endif()
  get_property(fixture_dir GLOBAL PROPERTY ACTUATE_SNAPSHOT_FIXTURE_${S_FIXTURE})
  if(NOT fixture_dir)
    message(FATAL_ERROR "actuate_add_snapshot_test(${S_NAME}): no fixture ${S_FIXTURE}; declare "
      "it with actuate_add_snapshot_fixture first")
  endif()

  if(NOT S_BASELINE)
    set(S_BASELINE ${S_NAME})
  endif()
  if(S_BASELINE_DIR)
    _actuate_snapshot_expand(baseline_dir ${fixture_dir} ${S_BASELINE_DIR})
  else()
    set(baseline_dir ${ACTUATE_SNAPSHOT_BASELINE_DIR})
  endif()
  if(NOT S_LABELS)
    set(S_LABELS snapshot xvfb)
  endif()
  set(baseline ${baseline_dir}/${S_BASELINE}.png)
  set(output ${ACTUATE_SNAPSHOT_OUTPUT_DIR}/${S_NAME}.png)
  _actuate_snapshot_expand(args ${fixture_dir} ${S_ARGS})
  set(expect "")
  if(S_WILL_FAIL)
    set(expect --expect-mismatch)
  endif()

  add_test(NAME snapshot.${S_NAME} COMMAND $<TARGET_FILE:snapshot_check>
    --name ${S_NAME} --baseline ${baseline} --output ${output}
    --threshold ${S_THRESHOLD} --tile-threshold ${S_TILE_THRESHOLD} ${expect}
    -- ${S_RENDERER} render ${args} --out ${output})
  set_tests_properties(snapshot.${S_NAME} PROPERTIES
    FIXTURES_REQUIRED ${S_FIXTURE} LABELS "${S_LABELS}")
  if(NOT S_WILL_FAIL AND NOT S_BASELINE_DIR)
    file(APPEND ${ACTUATE_SNAPSHOT_MANIFEST} "${S_NAME}\t${output}\t${baseline}\n")
  endif()
endfunction()

# Accept the outputs of the snapshots that failed (missing baseline or mismatch) as their new
# baselines; tests/snapshots/update-baselines.sh NAME... picks snapshots by name instead.
add_custom_target(update-snapshots
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/update-baselines.sh
    --manifest ${ACTUATE_SNAPSHOT_MANIFEST}
  COMMENT "Copying the outputs of failed snapshot tests over their baselines"
  USES_TERMINAL VERBATIM)

# ---------------------------------------------------------------------------------------------
# Self-test: the functions and snapshot_check end to end, snapshot_fake_render standing in for
# the renderer. The fixture draws the baselines into the build tree, in two ordered steps; one
# test must match (noise only), two must be rejected (one disc recoloured; one moved 10 px).
# ---------------------------------------------------------------------------------------------
set(selftest_renderer $<TARGET_FILE:snapshot_fake_render>)
actuate_add_snapshot_fixture(NAME snapshot-selftest PROGRAM ${selftest_renderer} COMMANDS
  "render --size 320x240 --out @FIXTURE_DIR@/baselines/scene.png"
  "render --size 320x240 --noise 1 --seed 7 --out @FIXTURE_DIR@/baselines/scene-noisy.png")
actuate_add_snapshot_test(NAME selftest.noisy FIXTURE snapshot-selftest BASELINE scene
  ARGS --size 320x240 --noise 1 --seed 3
  RENDERER ${selftest_renderer} BASELINE_DIR @FIXTURE_DIR@/baselines LABELS snapshot-selftest)
actuate_add_snapshot_test(NAME selftest.noisy-both FIXTURE snapshot-selftest BASELINE scene-noisy
  ARGS --size 320x240 --noise 1 --seed 11 THRESHOLD 0.95
  RENDERER ${selftest_renderer} BASELINE_DIR @FIXTURE_DIR@/baselines LABELS snapshot-selftest)
actuate_add_snapshot_test(NAME selftest.recoloured FIXTURE snapshot-selftest BASELINE scene
  ARGS --size 320x240 --change-disc 1 --recolour WILL_FAIL
  RENDERER ${selftest_renderer} BASELINE_DIR @FIXTURE_DIR@/baselines LABELS snapshot-selftest)
actuate_add_snapshot_test(NAME selftest.shifted FIXTURE snapshot-selftest BASELINE scene
  ARGS --size 320x240 --change-disc 3 --shift 10,0 WILL_FAIL
  RENDERER ${selftest_renderer} BASELINE_DIR @FIXTURE_DIR@/baselines LABELS snapshot-selftest)

# =============================================================================================
# Render snapshot tests: `actuate-cli render` on the results of simulated sessions (fixed seeds).
# Baselines: tests/snapshots/baselines/<name>.png, each looked at before it was committed
# (docs/testing.md says what each must show).
# =============================================================================================
# The drill: 120 trials, seed 1 (the demo's session), processed with the defaults. The last step
# saves the iso camera, which drill-camera-file renders from again.
actuate_add_snapshot_fixture(NAME drill COMMANDS
  "simulate --object drill --trials 120 --seed 1 --quiet --out @FIXTURE_DIR@/session"
  "process @FIXTURE_DIR@/session --quiet --out @FIXTURE_DIR@/result"
  "render @FIXTURE_DIR@/result --size 800x600 --out @FIXTURE_DIR@/iso.png --save-camera @FIXTURE_DIR@/iso-camera.json")
# The same session on a 400,000-point model: a large cloud.
actuate_add_snapshot_fixture(NAME drill-large COMMANDS
  "simulate --object drill --trials 120 --seed 1 --quiet --out @FIXTURE_DIR@/session"
  "process @FIXTURE_DIR@/session --quiet --model-points 400000 --out @FIXTURE_DIR@/result")

set(drill @FIXTURE_DIR@/result --size 800x600)
# The density in two views: trigger region hot, the rest of the explored part cool, the battery
# and the chuck (never explored) grey; the scalar bar labelled 0 to 0.4.
actuate_add_snapshot_test(NAME drill-iso FIXTURE drill ARGS ${drill} --view iso)
actuate_add_snapshot_test(NAME drill-front FIXTURE drill ARGS ${drill} --view front)
# Every colour map but the default (drill-iso is viridis), on the model and its scalar bar.
foreach(map paper inferno coolwarm grey)
  actuate_add_snapshot_test(NAME drill-colormap-${map} FIXTURE drill
    ARGS ${drill} --view front --layers model,scalarbar --colormap ${map})
endforeach()
# F as an absolute probability (0 to 1), with the no-evidence grey in the legend.
actuate_add_snapshot_test(NAME drill-range-0-1 FIXTURE drill
  ARGS ${drill} --view iso --range 0,1 --layers model,scalarbar,legend)
# The event clouds alone: T blue, A+ green round the trigger, A- red, with their counts.
actuate_add_snapshot_test(NAME drill-events FIXTURE drill
  ARGS ${drill} --view front --layers T,A+,A-,functional,legend)
# Everything: the surface, semi-transparent, and the axes.
actuate_add_snapshot_test(NAME drill-all-layers FIXTURE drill ARGS ${drill} --view iso --layers all)
# Light background, as for a paper figure.
actuate_add_snapshot_test(NAME drill-light FIXTURE drill
  ARGS ${drill} --view right --background white)
# A saved camera renders the same picture as the view it was saved from.
actuate_add_snapshot_test(NAME drill-camera-file FIXTURE drill BASELINE drill-iso
  ARGS ${drill} --camera @FIXTURE_DIR@/iso-camera.json)
# A large cloud (400,000 points).
actuate_add_snapshot_test(NAME drill-large FIXTURE drill-large
  ARGS @FIXTURE_DIR@/result --size 800x600 --view iso --point-size 2)

# A stapler from 30 trials (seed 5): registration not confident, with a free slide (26 mm), two
# turns, a second hypothesis and five next touches (issue 16: what registration is unsure of).
actuate_add_snapshot_fixture(NAME stapler COMMANDS
  "simulate --object stapler --trials 30 --seed 5 --quiet --out @FIXTURE_DIR@/session"
  "process @FIXTURE_DIR@/session --quiet --next-touches 5 --out @FIXTURE_DIR@/result")
set(stapler @FIXTURE_DIR@/result --size 1280x960)
# The default layers: the density, the events, the orange slide arrow and turn arcs with their
# ranges, the cyan numbered next touches, the other pose's events faint.
actuate_add_snapshot_test(NAME stapler-default FIXTURE stapler ARGS ${stapler} --view iso)
# Only the model, what is free and where to touch next.
actuate_add_snapshot_test(NAME stapler-uncertainty FIXTURE stapler
  ARGS ${stapler} --view iso --layers model,unconstrained,next-touches,scalarbar,legend)
# The model coloured by the evidence n+ + n- and by F's range over the hypotheses.
actuate_add_snapshot_test(NAME stapler-evidence FIXTURE stapler
  ARGS ${stapler} --view iso --color-by evidence)
actuate_add_snapshot_test(NAME stapler-spread FIXTURE stapler
  ARGS ${stapler} --view iso --color-by spread)

# The comparison can fail: changed scenes against drill-iso's baseline must be rejected.
actuate_add_snapshot_test(NAME reject-colormap FIXTURE drill BASELINE drill-iso WILL_FAIL
  ARGS ${drill} --view iso --colormap inferno)
actuate_add_snapshot_test(NAME reject-camera FIXTURE drill BASELINE drill-iso WILL_FAIL
  ARGS ${drill} --camera ${CMAKE_CURRENT_SOURCE_DIR}/cameras/drill-iso-moved.json)
actuate_add_snapshot_test(NAME reject-point-size FIXTURE drill BASELINE drill-iso WILL_FAIL
  ARGS ${drill} --view iso --point-size 5)
actuate_add_snapshot_test(NAME reject-no-events FIXTURE drill BASELINE drill-iso WILL_FAIL
  ARGS ${drill} --view iso --layers model,functional,scalarbar,legend)

# The whole workbench window on the demo (actuate --demo --screenshot), against its baseline.
# What varied between runs, and how it is pinned (docs/testing.md, "The workbench window"):
# - the status bar's "Register (SAC-IA + ICP) done in 3.05 s: ..." (the registration's wall
#   clock; the only pixels that differed between runs): masked from "done in" to the right edge
#   of the status bar, since a longer time moves the rest of the line;
# - what earlier runs left in the settings and cache folders (the demo session is simulated once
#   into the cache and reused while it reads, so a stale one would outlive a simulator change;
#   the window's geometry and state are restored from the settings): both are emptied first.
# Measured so (1600x1000, this mask): five runs are pixel-identical to each other and to the
# baseline (mean and worst tile 1.00000). One character of a dock label changed ("ground truth"
# to "ground-truth" in the session summary) gives a worst tile of 0.798 (mean 0.99999); the
# density in inferno instead of viridis a mean of 0.984 and a worst tile of 0.090. The defaults'
# tile threshold, 0.90, sits between 1.0 and 0.80 with 0.1 on either side (docs/testing.md: a
# render that only differs by noise of 1 grey level or half a pixel stays above 0.93); the mean,
# 0.99, between 1.0 and the colour map's 0.984.
if(ACTUATE_SNAPSHOT_CAN_RENDER AND TARGET actuate)
  set(out ${ACTUATE_SNAPSHOT_OUTPUT_DIR}/main-window-demo.png)
  set(config ${CMAKE_CURRENT_BINARY_DIR}/gui-config)
  set(cache ${CMAKE_CURRENT_BINARY_DIR}/gui-cache)
  add_test(NAME snapshot.main-window-demo.fresh COMMAND ${CMAKE_COMMAND} -E rm -rf ${config} ${cache})
  set_tests_properties(snapshot.main-window-demo.fresh PROPERTIES LABELS "snapshot;gui;xvfb"
    FIXTURES_SETUP main-window-fresh)
  add_test(NAME snapshot.main-window-demo COMMAND $<TARGET_FILE:snapshot_check>
    --name main-window-demo --baseline ${ACTUATE_SNAPSHOT_BASELINE_DIR}/main-window-demo.png
    --output ${out} --threshold 0.99 --tile-threshold 0.90 --mask 208,972,1392,28
    -- $<TARGET_FILE:actuate> --demo --size 1600x1000 --screenshot ${out})
  set_tests_properties(snapshot.main-window-demo PROPERTIES LABELS "snapshot;gui;xvfb" TIMEOUT 300
    RUN_SERIAL TRUE  # a Qt process: see tests/gui/CMakeLists.txt
    FIXTURES_REQUIRED main-window-fresh
    ENVIRONMENT "XDG_CONFIG_HOME=${config};XDG_CACHE_HOME=${cache}")
  file(APPEND ${ACTUATE_SNAPSHOT_MANIFEST}
    "main-window-demo\t${out}\t${ACTUATE_SNAPSHOT_BASELINE_DIR}/main-window-demo.png\n")
endif()
