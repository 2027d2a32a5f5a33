#include "SessionWriter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <system_error>

#include "AudioFile.h"
#include "SessionIoDetail.h"
#include "SessionJson.h"
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;
using detail::Json;
using detail::OutputFile;

namespace {

[[noreturn]] void refuse(const std::string& problem) {
  throw Error("writeSession: " + problem + " (the session would not be readable)");
}

// Refuses, before anything is written, a session that the reader would refuse, so that a writer
// bug shows here and not when a colleague opens the folder.
void validate(const Session& s) {
  if (s.behavior != "squeeze" && s.behavior != "press")
    refuse("behavior '" + s.behavior + "' is neither squeeze nor press");
  const std::pair<const char*, const std::string*> paths[] = {{"audio", &s.files.audio},
                                                              {"tactile", &s.files.tactile},
                                                              {"poses", &s.files.poses},
                                                              {"trials", &s.files.trials}};
  for (const auto& [what, path] : paths) {
    const std::string problem = detail::sessionPathProblem(*path);
    if (!problem.empty()) refuse(std::string(what) + " file: " + problem);
  }
  if (!s.files.model.empty()) {
    const std::string problem = detail::sessionPathProblem(s.files.model);
    if (!problem.empty()) refuse("model: " + problem);
  }

  if (s.arrays.empty()) refuse("no tactile arrays");
  int cells = 0;
  for (std::size_t i = 0; i < s.arrays.size(); ++i) {
    const TactileArrayLayout& a = s.arrays[i];
    if (a.name.empty() || a.name.find_first_of(",\r\n") != std::string::npos)
      refuse("array name '" + a.name + "' is empty or holds a comma or line break");
    if (s.arrayIndex(a.name) != static_cast<int>(i)) refuse("duplicate array name " + a.name);
    if (a.rows < 1 || a.rows > 1024 || a.cols < 1 || a.cols > 1024)
      refuse("array " + a.name + " has a size outside 1 to 1024");
    if (!(a.pitchX > 0) || !(a.pitchY > 0) || !std::isfinite(a.pitchX) || !std::isfinite(a.pitchY))
      refuse("array " + a.name + " has a pitch that is not positive");
    cells += a.cellCount();
  }
  for (const auto& name : s.localizationArrays)
    if (s.arrayIndex(name) < 0) refuse("localization array " + name + " is not an array");
  if (s.arrayIndex(s.actuationArray) < 0)
    refuse("actuation array '" + s.actuationArray + "' is not an array");

  const TactileData& t = s.tactile;
  if (t.totalCells != cells)
    refuse("tactile data has " + std::to_string(t.totalCells) + " cells, the arrays " +
           std::to_string(cells));
  if (t.values.size() != t.times.size() * static_cast<std::size_t>(cells))
    refuse("tactile values do not fill times x cells");
  if (t.times.empty()) refuse("no tactile samples");
  for (std::size_t i = 0; i < t.times.size(); ++i)
    if (!(t.times[i] >= 0) || (i > 0 && !(t.times[i] > t.times[i - 1])))
      refuse("tactile times are not >= 0 and strictly increasing (sample " + std::to_string(i) +
             ")");
  for (std::size_t i = 0; i < t.values.size(); ++i)
    if (!std::isfinite(t.values[i]))
      refuse("tactile value of sample " + std::to_string(i / static_cast<std::size_t>(cells)) +
             " is not finite");

  for (const auto& a : s.arrays) {
    const auto it = s.poses.find(a.name);
    if (it == s.poses.end() || it->second.empty()) refuse("no poses for array " + a.name);
  }
  for (const auto& [name, track] : s.poses) {
    if (name.empty() || name.find_first_of(",\r\n") != std::string::npos)
      refuse("pose frame name '" + name + "' is empty or holds a comma or line break");
    const auto& times = track.times();
    for (std::size_t i = 0; i < times.size(); ++i)
      if (!(times[i] >= 0) || (i > 0 && !(times[i] > times[i - 1])))
        refuse("pose times of " + name + " are not >= 0 and strictly increasing");
    for (const Pose& p : track.poses())
      if (!p.position.allFinite() || !p.rotation.coeffs().allFinite() || p.rotation.norm() < 1e-12)
        refuse("a pose of " + name + " is not finite or has a zero quaternion");
  }

  if (!(s.audio.sampleRate >= 1)) refuse("audio sample rate is not positive");
  if (s.trials.empty()) refuse("no trials");
  const double end = s.duration() + 1.0 / s.audio.sampleRate;
  for (std::size_t i = 0; i < s.trials.size(); ++i) {
    const Trial& tr = s.trials[i];
    const std::string which = "trial " + std::to_string(tr.index);
    if (!(tr.localizeStart >= 0 && tr.localizeStart < tr.localizeEnd &&
          tr.localizeEnd <= tr.actuateStart && tr.actuateStart < tr.actuateEnd))
      refuse(which + ": stages out of order");
    if (tr.actuateEnd > end) refuse(which + " ends after the audio");
    if (i > 0 && tr.localizeStart < s.trials[i - 1].actuateEnd)
      refuse(which + " overlaps the trial before it");
    for (std::size_t k = 0; k < i; ++k)
      if (s.trials[k].index == tr.index) refuse(which + " appears twice");
  }

  if (s.groundTruth) {
    for (const GroundTruthTrial& g : s.groundTruth->trials) {
      if (std::none_of(s.trials.begin(), s.trials.end(),
                       [&](const Trial& tr) { return tr.index == g.trial; }))
        refuse("ground truth for trial " + std::to_string(g.trial) + ", which is not a trial");
      for (const auto& name : g.touched)
        if (s.arrayIndex(name) < 0) refuse("ground truth names array " + name + ", not an array");
      for (const auto& [name, point] : g.contacts)
        if (s.arrayIndex(name) < 0) refuse("ground truth names array " + name + ", not an array");
    }
  }
}

// Merges the keys a reader did not know back into the manifest: top-level keys after ours,
// keys of known sections into those sections, keys of arrays (by name) into those arrays.
void mergeUnknownKeys(Json& manifest, const std::string& text) {
  if (text.empty()) return;
  Json unknown;
  try {
    unknown = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw Error(std::string("writeSession: unknownManifestKeys is not JSON: ") + e.what());
  }
  if (!unknown.is_object()) throw Error("writeSession: unknownManifestKeys is not a JSON object");
  for (auto& [key, value] : unknown.items()) {
    auto it = manifest.find(key);
    if (it == manifest.end()) {
      manifest[key] = value;
    } else if (it->is_object() && value.is_object()) {
      for (auto& [childKey, child] : value.items()) {
        if (key == "tactile" && childKey == "arrays" && child.is_object()) {
          for (Json& array : (*it)["arrays"]) {
            const auto extra = child.find(array["name"].get<std::string>());
            if (extra == child.end() || !extra->is_object()) continue;
            for (auto& [k, v] : extra->items())
              if (!array.contains(k)) array[k] = v;
          }
        } else if (!it->contains(childKey)) {
          (*it)[childKey] = child;
        }
      }
    }
    // A key that this version knows as a value keeps the session's value.
  }
}

Json manifestJson(const Session& s) {
  Json m = Json::object();
  m["format"] = "audio-tactile-session";
  m["version"] = 1;
  m["object"] = s.object;
  m["behavior"] = s.behavior;
  if (!s.files.model.empty()) m["model"] = s.files.model;
  // The writer keeps only the chosen channel, so the file it writes is mono.
  m["audio"] = {{"file", s.files.audio}, {"channel", 0}};
  Json arrays = Json::array();
  for (const auto& a : s.arrays)
    arrays.push_back({{"name", a.name},
                      {"rows", a.rows},
                      {"cols", a.cols},
                      {"pitch", Json::array({a.pitchX, a.pitchY})}});
  m["tactile"] = {{"file", s.files.tactile},
                  {"arrays", std::move(arrays)},
                  {"localization_arrays", s.localizationArrays},
                  {"actuation_array", s.actuationArray}};
  m["poses"] = {{"file", s.files.poses}};
  m["trials"] = {{"file", s.files.trials}};
  m["notes"] = s.notes;
  mergeUnknownKeys(m, s.unknownManifestKeys);
  return m;
}

void writeText(const fs::path& file, const std::string& text) {
  detail::writeFileAtomically(file, [&](const fs::path& temp) {
    OutputFile out(temp);
    out.write(text);
    out.close();
  });
}

void writeTactile(const Session& s, const fs::path& file) {
  detail::writeFileAtomically(file, [&](const fs::path& temp) {
    OutputFile out(temp);
    out.write("t");
    for (const auto& a : s.arrays)
      for (int c = 0; c < a.cellCount(); ++c) {
        out.write(',');
        out.write(a.name);
        out.write('_');
        out.writeInteger(c);
      }
    out.write('\n');
    const auto cells = static_cast<std::size_t>(s.tactile.totalCells);
    for (std::size_t i = 0; i < s.tactile.times.size(); ++i) {
      out.writeNumber(s.tactile.times[i]);
      const float* row = s.tactile.values.data() + i * cells;
      for (std::size_t c = 0; c < cells; ++c) {
        out.write(',');
        out.writeNumber(row[c]);
      }
      out.write('\n');
    }
    out.close();
  });
}

void writePoses(const Session& s, const fs::path& file) {
  // The manifest's arrays first, then any other frames the session carries.
  std::vector<std::pair<const std::string*, const PoseTrack*>> tracks;
  for (const auto& a : s.arrays) tracks.emplace_back(&a.name, &s.poses.at(a.name));
  for (const auto& [name, track] : s.poses)
    if (s.arrayIndex(name) < 0) tracks.emplace_back(&name, &track);

  detail::writeFileAtomically(file, [&](const fs::path& temp) {
    OutputFile out(temp);
    out.write("t,frame,x,y,z,qx,qy,qz,qw\n");
    // Rows of all frames interleaved by time, as a robot logs them; ties in the order above.
    std::vector<std::size_t> next(tracks.size(), 0);
    for (;;) {
      std::size_t best = tracks.size();
      double bestTime = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < tracks.size(); ++k)
        if (next[k] < tracks[k].second->size() && tracks[k].second->times()[next[k]] < bestTime) {
          best = k;
          bestTime = tracks[k].second->times()[next[k]];
        }
      if (best == tracks.size()) break;
      const Pose& p = tracks[best].second->poses()[next[best]++];
      const Eigen::Quaterniond q = p.rotation.normalized();
      out.writeNumber(bestTime);
      out.write(',');
      out.write(*tracks[best].first);
      for (double v :
           {p.position.x(), p.position.y(), p.position.z(), q.x(), q.y(), q.z(), q.w()}) {
        out.write(',');
        out.writeNumber(v);
      }
      out.write('\n');
    }
    out.close();
  });
}

void writeTrials(const Session& s, const fs::path& file) {
  detail::writeFileAtomically(file, [&](const fs::path& temp) {
    OutputFile out(temp);
    out.write("trial,localize_start,localize_end,actuate_start,actuate_end\n");
    for (const Trial& t : s.trials) {
      out.writeInteger(t.index);
      for (double v : {t.localizeStart, t.localizeEnd, t.actuateStart, t.actuateEnd}) {
        out.write(',');
        out.writeNumber(v);
      }
      out.write('\n');
    }
    out.close();
  });
}

Json finiteNumber(double v, const char* what) {
  if (!std::isfinite(v)) throw Error(std::string("writeGroundTruth: ") + what + " is not finite");
  return v;
}

Json vector3Json(const Eigen::Vector3d& v, const char* what) {
  return Json::array(
      {finiteNumber(v.x(), what), finiteNumber(v.y(), what), finiteNumber(v.z(), what)});
}

Json groundTruthJson(const GroundTruth& truth) {
  Json doc = Json::object();
  Json matrix = Json::array();
  for (int r = 0; r < 4; ++r) {
    Json row = Json::array();
    for (int c = 0; c < 4; ++c)
      row.push_back(finiteNumber(truth.modelFromRobot(r, c), "model_from_robot"));
    matrix.push_back(std::move(row));
  }
  doc["model_from_robot"] = std::move(matrix);
  doc["functional_point"] = vector3Json(truth.functionalPoint, "functional_point");
  doc["functional_radius"] = finiteNumber(truth.functionalRadius, "functional_radius");
  Json trials = Json::array();
  for (const GroundTruthTrial& t : truth.trials) {
    Json trial = {{"trial", t.trial}, {"actuated", t.actuated}, {"touched", t.touched}};
    // The simulator's extras, only when there are any.
    if (!t.contacts.empty()) {
      Json contacts = Json::object();
      for (const auto& [array, point] : t.contacts) contacts[array] = vector3Json(point, "contact");
      trial["contacts"] = std::move(contacts);
    }
    if (t.actuationTime) trial["actuation_time"] = finiteNumber(*t.actuationTime, "actuation_time");
    if (t.touchTime) trial["touch_time"] = finiteNumber(*t.touchTime, "touch_time");
    trials.push_back(std::move(trial));
  }
  doc["trials"] = std::move(trials);
  if (truth.simulator) {
    const SimulatorRecord& r = *truth.simulator;
    Json sim = Json::object();
    sim["seed"] = r.seed;
    sim["trials"] = r.trials;
    sim["object"] = r.object;
    sim["model"] = r.model.empty() ? Json(nullptr) : Json(r.model);
    sim["functional_point"] =
        r.functionalPoint ? vector3Json(*r.functionalPoint, "simulator.functional_point") : Json(nullptr);
    sim["functional_radius"] = finiteNumber(r.functionalRadius, "simulator.functional_radius");
    sim["explore_radius"] = finiteNumber(r.exploreRadius, "simulator.explore_radius");
    sim["behavior"] = r.behavior.empty() ? Json(nullptr) : Json(r.behavior);
    sim["fk_sigma"] = finiteNumber(r.fkSigma, "simulator.fk_sigma");
    sim["fk_rotation_sigma_deg"] = finiteNumber(r.fkRotationSigmaDeg, "simulator.fk_rotation_sigma_deg");
    sim["tactile_noise"] = finiteNumber(r.tactileNoise, "simulator.tactile_noise");
    Json probes = Json::array();
    for (const SimulatorRecord::Probe& p : r.probes)
      probes.push_back({{"point", vector3Json(p.point, "simulator.probes.point")},
                        {"approach", vector3Json(p.approach, "simulator.probes.approach")},
                        {"array", p.array}});
    sim["probes"] = std::move(probes);
    doc["simulator"] = std::move(sim);
  }
  return doc;
}

}  // namespace

void writeGroundTruth(const GroundTruth& truth, const fs::path& file) {
  writeText(file, detail::prettyJson(groundTruthJson(truth)));
}

void writeSession(const Session& session, const fs::path& folder,
                  const SessionWriteOptions& options) {
  validate(session);
  const std::string& encoding = options.audioEncoding;
  if (encoding != "pcm16" && encoding != "pcm24" && encoding != "float32")
    throw Error("writeSession: unknown audio encoding '" + encoding +
                "' (expected pcm16, pcm24 or float32)");
  // Both documents before touching the disk: they may throw.
  const std::string manifest = detail::prettyJson(manifestJson(session));
  const std::string truth =
      session.groundTruth ? detail::prettyJson(groundTruthJson(*session.groundTruth)) : "";
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec)
    throw FileError(detail::displayPath(folder), 0, "",
                    "cannot create the folder: " + ec.message());
  for (const std::string* name : {&session.files.audio, &session.files.tactile,
                                  &session.files.poses, &session.files.trials}) {
    fs::create_directories((folder / *name).parent_path(), ec);
  }

  writeWav(folder / session.files.audio, session.audio, options.audioEncoding);
  writeTactile(session, folder / session.files.tactile);
  writePoses(session, folder / session.files.poses);
  writeTrials(session, folder / session.files.trials);
  const fs::path truthFile = folder / "ground_truth.json";
  if (session.groundTruth)
    writeText(truthFile, truth);
  else
    fs::remove(truthFile, ec);  // a stale one would be read back as this session's
  // The manifest last: a folder with a session.json is complete.
  writeText(folder / "session.json", manifest);
}

}  // namespace actuate
