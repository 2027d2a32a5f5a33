# The .deb: built with CPack, unpacked into a scratch root with dpkg -x, and its actuate-cli run
# from there. Checks what the package holds and what it depends on (runtime packages only).
find_program(DPKG dpkg)
find_program(DPKG_SHLIBDEPS dpkg-shlibdeps)
if(DPKG AND DPKG_SHLIBDEPS AND ACTUATE_BUILD_GUI)
  add_test(NAME packaging.deb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_deb.sh ${CMAKE_BINARY_DIR}
      ${CMAKE_CURRENT_BINARY_DIR}/work ${PROJECT_VERSION})
  # cpack installs the whole build tree: after every executable exists, and alone.
  set_tests_properties(packaging.deb PROPERTIES LABELS packaging TIMEOUT 600 RUN_SERIAL TRUE)
endif()
