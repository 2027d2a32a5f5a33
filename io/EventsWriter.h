#pragma once
// Detection results as files other tools read: events.csv (one row per trial) and the event
// clouds T, A+, A- as PLY with per-point trial, array and time.
#include <filesystem>
#include <string>
#include <vector>

#include "model/EventDetector.h"
#include "model/Session.h"

namespace actuate {

// Columns: trial, actuated (0/1), actuation_time (s, empty when none), then touch_NAME for every
// array of the session (the touch time, empty when none); then where those values came from:
// actuated_source and touch_NAME_source for every array (`manual`: an annotation's, `detected`:
// the detector's), and excluded (0/1: an annotation left the trial out of every cloud). The
// values are the ones in use, manual where an annotation set them. Written atomically.
void writeEventsCsv(const Session& session, const DetectionResult& result,
                    const std::filesystem::path& file);

// Binary PLY (or PCD, by extension): x y z (float64, metres, robot frame), trial (int32), array
// (int32, index into the session's arrays), time (float64, s).
void writeEventCloudPly(const std::vector<CloudPoint>& points, const Session& session,
                        const std::filesystem::path& file);

}  // namespace actuate
