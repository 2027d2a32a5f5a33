#pragma once
// Whether Debian's python3-rosbag and python3-genpy are there to write the tests' bags
// (tests/data/rosbag_writer.py). They are in packaging/debian-packages.txt; a machine without them
// skips the bag tests and says why. The including target defines ACTUATE_PYTHON.
#include <cstdlib>

namespace actuate::test {

inline bool havePythonRosbag() {
  static const bool ok =
      std::system("\"" ACTUATE_PYTHON "\" -c \"import rosbag, genpy.dynamic\" > /dev/null 2>&1") == 0;
  return ok;
}

}  // namespace actuate::test

#define SKIP_WITHOUT_ROSBAG()                 \
  if (!::actuate::test::havePythonRosbag()) \
  GTEST_SKIP() << ACTUATE_PYTHON " has no rosbag/genpy (python3-rosbag, python3-genpy): no bag to write"
