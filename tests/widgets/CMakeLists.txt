# tests/widgets/: the data the timeline and tactile views show (model/TrialTimeline) against the
# session, the spectrogram and the detector; and the two QPainter views (widgets/TimelineView,
# widgets/TactileHeatmapView) painted on Qt's offscreen platform, so that no X is needed.
# Screenshots go to the work folder, or to $ACTUATE_WIDGET_SCREENSHOTS.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/work)
actuate_add_gtest(test_trial_timeline SOURCES test_trial_timeline.cpp LIBS actuate_sim)
if(ACTUATE_BUILD_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
  actuate_add_gtest(test_widget_views SOURCES test_timeline_view.cpp test_tactile_heatmap_view.cpp
    LIBS actuate_widgets actuate_sim Qt5::Test)
  # The parameters dock's panel: its fields, undo merge ids and Undo/Redo keys in a spin box.
  actuate_add_gtest(test_parameters_panel SOURCES test_parameters_panel.cpp
    LIBS actuate_widgets Qt5::Test)
endif()
