# The scene builder, cameras and the offscreen renderer (widgets/Scene, model/Camera,
# io/CameraFile, widgets/OffscreenRenderer). Rendering cases need X: the suite runs under xvfb-run.
if(ACTUATE_BUILD_GUI)
  actuate_add_gtest(test_scene SOURCES test_camera.cpp test_scene.cpp
    LIBS actuate_scene XVFB)
endif()
