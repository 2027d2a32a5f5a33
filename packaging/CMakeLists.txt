# packaging/: the desktop entry, icon (resources/actuate.svg) and MIME type, and the .deb (CPack):
#   cmake --build build --target package     -> build/actuate_<version>_<arch>.deb
# The package depends on the runtime libraries the executables link (dpkg-shlibdeps finds them:
# Debian's runtime packages, not the -dev ones), and on the plugins Qt loads at run time, which
# no executable links and dpkg-shlibdeps therefore misses: libqt5svg5 draws the SVG icons, and
# libqt5multimedia5-plugins holds the audio outputs (ALSA, PulseAudio) that play a trial.
if(ACTUATE_BUILD_GUI)
  install(FILES actuate.desktop DESTINATION share/applications)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/actuate.svg
    DESTINATION share/icons/hicolor/scalable/apps)
  install(FILES actuate-mime.xml DESTINATION share/mime/packages RENAME actuate.xml)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME actuate)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Actuate developers <actuate@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Workbench for where pressing a hand-held tool actuates it (robot touch, audio, 3D model)")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Added to what dpkg-shlibdeps finds: the qsvg icon engine and image plugins (resources/), and
# Qt Multimedia's audio plugins (without them the workbench finds no output and cannot play).
# librosbag-storage4d: the ROS 1 bag reader (io/RosBag.cpp), named here as well.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "librosbag-storage4d")
if(ACTUATE_BUILD_GUI)
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", libqt5svg5, libqt5multimedia5-plugins")
endif()
# Xvfb and xauth for rendering on machines without a display (actuate-cli render under xvfb-run).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "xvfb, xauth")
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/package)
include(CPack)
