#pragma once
// The actuate-touches file (issue 15): touches the robot is asked to make next, as `suggest`
// writes them and `simulate --touches` replays them:
//   {"format": "actuate-touches", "version": 1,
//    "touches": [{"model_point": [x, y, z], "model_normal": [..], "robot_point": [..],
//                 "robot_approach": [..], "array": "f3", "gain": g, "gain_kind": "..."}]}
// transform.json ("next_touches") and report.json ("registration" -> "next_touches") carry the
// same list.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/NextTouches.h"

namespace actuate {

// The list (what "touches" and "next_touches" hold). ordered_json, as every JSON of io/ (keys
// in the order written).
nlohmann::ordered_json touchesToJson(const std::vector<NextTouch>& touches);
// Reads such a list. robot_point, robot_approach (non-zero; normalised here) and array are
// required; model_point, model_normal, gain and gain_kind are optional. Errors are FileErrors
// naming `where` (the file) and the entry: "touches.json: touches[2]: robot_approach is a zero
// vector"; `prefix` is the list's key path ("touches", "registration.next_touches").
std::vector<NextTouch> touchesFromJson(const nlohmann::ordered_json& list, const std::string& where,
                                       const std::string& prefix = "touches");
// Written atomically (a temporary renamed over `file`).
void writeTouchesFile(const std::filesystem::path& file, const std::vector<NextTouch>& touches);
// An actuate-touches file, or a transform.json / report.json: its next_touches (report.json:
// under "registration"). With `knownArrays`, an entry naming another array is an error that
// lists them.
std::vector<NextTouch> readTouchesFile(const std::filesystem::path& file,
                                       const std::vector<std::string>& knownArrays = {});

}  // namespace actuate
