#include "app/cli/BatchSummary.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>
#include <vector>

#ifdef ACTUATE_HAVE_RENDER
#include "app/cli/BatchPlot.h"
#endif
#include "model/Error.h"

namespace actuate {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

std::string readText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file.string(), 0, "", "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Json readJson(const fs::path& file) {
  try {
    return Json::parse(readText(file));
  } catch (const Json::exception& e) {
    throw FileError(file.string(), 0, "", std::string("invalid JSON: ") + e.what());
  }
}

// evaluate --json's figures as flat columns: nested keys joined by '.', a 3-vector as _x/_y/_z;
// the per-direction list (unconstrained_components) and the two paths are left out.
void flatten(const Json& j, const std::string& prefix, std::vector<std::pair<std::string, Json>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const Json& v = it.value();
    if (v.is_object()) {
      flatten(v, key, out);
    } else if (v.is_array()) {
      if (v.size() == 3 && v[0].is_number())
        for (int k = 0; k < 3; ++k) out.emplace_back(key + "_" + "xyz"[k], v[static_cast<std::size_t>(k)]);
    } else {
      out.emplace_back(key, v);
    }
  }
}

struct Row {
  std::size_t index = 0;
  std::string session, label;
  fs::path folder;  // relative to the batch folder
  Json sweep;
  std::vector<std::pair<std::string, Json>> cells;  // after the sweep columns
  bool snapshot = false;
};

Row readRow(const fs::path& dir, const fs::path& folder) {
  const Json meta = readJson(folder / "batch.json");
  const Json report = readJson(folder / "report.json");
  const fs::path reportFile = folder / "report.json";
  Row row;
  try {
    row.index = meta.at("index").get<std::size_t>();
    row.session = meta.at("session").get<std::string>();
    row.label = meta.at("label").get<std::string>();
    row.sweep = meta.at("sweep");
    row.folder = fs::relative(folder, dir);
    const Json& counts = report.at("counts");
    long touches = 0;
    for (const auto& t : counts.at("touches")) touches += t.get<long>();
    const Json& reg = report.at("registration");
    const Json& peak = report.at("density").at("peak");
    row.cells = {{"trials", counts.at("trials")},
                 {"actuated", counts.at("actuated")},
                 {"touches", touches},
                 {"method", reg.at("method")},
                 {"confident", reg.at("confident")},
                 {"hypotheses", reg.at("hypotheses").size()}};
    for (int k = 0; k < 3; ++k)
      row.cells.emplace_back(std::string("peak_") + "xyz"[k],
                             peak.is_null() ? Json(nullptr) : peak.at("point").at(static_cast<std::size_t>(k)));
  } catch (const Json::exception& e) {
    throw FileError(reportFile.string(), 0, "", std::string("not a batch result: ") + e.what());
  }
  if (fs::exists(folder / "evaluation.json")) {
    Json ev = readJson(folder / "evaluation.json");
    ev.erase("dir");
    ev.erase("session");
    flatten(ev, "", row.cells);
  }
  row.snapshot = fs::exists(folder / "snapshot.png");
  return row;
}

std::string cellText(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();  // numbers round-trip; true/false
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

void writeAtomically(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw FileError(tmp.string(), 0, "", "cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw FileError(file.string(), 0, "", "cannot rename into place: " + ec.message());
}

// The figures plotted against a swept value, when the rows have them.
const std::vector<std::string>& plottedFigures() {
  static const std::vector<std::string> f = {
      "actuated", "touches", "hypotheses", "registration.rotation_error_deg",
      "registration.translation_error_m", "detection.actuation.precision",
      "detection.actuation.recall", "detection.touch.precision", "detection.touch.recall",
      "density.f_peak.distance_m"};
  return f;
}

}  // namespace

SummaryFiles writeBatchSummary(const fs::path& dir, bool plots) {
  std::vector<Row> rows;
  for (const auto& s : fs::directory_iterator(dir)) {
    if (!s.is_directory() || s.path().filename().string()[0] == '.') continue;
    for (const auto& r : fs::directory_iterator(s.path())) {
      if (!r.is_directory() || r.path().filename().string()[0] == '.') continue;
      if (!fs::exists(r.path() / "batch.json") || !fs::exists(r.path() / "report.json")) continue;
      rows.push_back(readRow(dir, r.path()));
    }
  }
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return std::tie(a.index, a.session, a.label) < std::tie(b.index, b.session, b.label);
  });
  // Columns: the union, in the order first met (the swept keys after `sweep`).
  std::vector<std::string> sweepKeys, columns;
  auto add = [](std::vector<std::string>& list, const std::string& c) {
    if (std::find(list.begin(), list.end(), c) == list.end()) list.push_back(c);
  };
  for (const Row& r : rows) {
    for (auto it = r.sweep.begin(); it != r.sweep.end(); ++it) add(sweepKeys, it.key());
    for (const auto& [c, v] : r.cells) add(columns, c);
  }
  auto value = [](const Row& r, const std::string& c) -> Json {
    for (const auto& [k, v] : r.cells)
      if (k == c) return v;
    return nullptr;
  };

  std::string csv = "session,sweep";
  for (const auto& k : sweepKeys) csv += "," + csvField(k);
  for (const auto& c : columns) csv += "," + csvField(c);
  csv += "\n";
  for (const Row& r : rows) {
    csv += csvField(r.session) + "," + csvField(r.label);
    for (const auto& k : sweepKeys) csv += "," + csvField(r.sweep.contains(k) ? cellText(r.sweep[k]) : "");
    for (const auto& c : columns) csv += "," + csvField(cellText(value(r, c)));
    csv += "\n";
  }
  writeAtomically(dir / "summary.csv", csv);

  SummaryFiles result;
  result.rows = rows.size();
  std::string plotHtml;
#ifdef ACTUATE_HAVE_RENDER
  // One plot per swept key and figure: a line per session and per value of the other keys,
  // against the swept value. A key with a value that is not a number (a method, a rule, a
  // switch) is plotted by category: its values in the order the sweep gave them.
  if (plots) {
    for (const std::string& key : sweepKeys) {
      std::vector<std::string> categories;
      bool numeric = true;
      for (const Row& r : rows)
        if (r.sweep.contains(key)) numeric = numeric && r.sweep[key].is_number();
      if (!numeric)
        for (const Row& r : rows)
          if (r.sweep.contains(key)) {
            const std::string v = cellText(r.sweep[key]);
            if (std::find(categories.begin(), categories.end(), v) == categories.end()) categories.push_back(v);
          }
      const auto xOf = [&](const Json& v) {
        if (numeric) return v.get<double>();
        return static_cast<double>(std::find(categories.begin(), categories.end(), cellText(v)) - categories.begin());
      };
      for (const std::string& figure : plottedFigures()) {
        if (std::find(columns.begin(), columns.end(), figure) == columns.end()) continue;
        std::map<std::string, PlotSeries> series;
        for (const Row& r : rows) {
          if (!r.sweep.contains(key)) continue;
          const Json y = value(r, figure);
          if (!y.is_number() && !y.is_boolean()) continue;
          std::string name = r.session;
          for (auto it = r.sweep.begin(); it != r.sweep.end(); ++it)
            if (it.key() != key) name += " " + it.key() + "=" + cellText(it.value());
          PlotSeries& s = series[name];
          s.name = name;
          s.x.push_back(xOf(r.sweep[key]));
          s.y.push_back(y.is_boolean() ? (y.get<bool>() ? 1.0 : 0.0) : y.get<double>());
        }
        if (series.empty()) continue;
        std::vector<PlotSeries> list;
        for (auto& [n, s] : series) list.push_back(s);
        const fs::path png = dir / "plots" / (key + "--" + figure + ".png");
        fs::create_directories(png.parent_path());
        renderLinePlot(figure + " against " + key, key, figure, list, png, 640, 400, categories);
        std::string against = key;
        if (!categories.empty()) {
          against += " (";
          for (std::size_t i = 0; i < categories.size(); ++i) against += (i ? ", " : "") + categories[i];
          against += ")";
        }
        plotHtml += "<figure><img src=\"" + html(fs::relative(png, dir).string()) + "\" alt=\"" +
                    html(figure) + "\"><figcaption>" + html(figure) + " against " + html(against) +
                    "</figcaption></figure>\n";
        ++result.plots;
      }
    }
  }
#else
  (void)plots;
  (void)plottedFigures;
#endif

  std::string page =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Actuate batch summary</title>\n"
      "<style>body{font-family:sans-serif}table{border-collapse:collapse;font-size:12px}"
      "td,th{border:1px solid #ccc;padding:2px 4px;text-align:right}td.t{text-align:left}"
      "figure{display:inline-block;margin:4px}img.thumb{width:160px}</style></head><body>\n"
      "<h1>Batch summary</h1>\n<p>" + std::to_string(rows.size()) +
      " result(s); the same table as <a href=\"summary.csv\">summary.csv</a>.</p>\n";
  if (!plotHtml.empty()) page += "<h2>Figures against the swept values</h2>\n" + plotHtml;
  page += "<table>\n<tr><th>snapshot</th><th>session</th><th>sweep</th>";
  for (const auto& k : sweepKeys) page += "<th>" + html(k) + "</th>";
  for (const auto& c : columns) page += "<th>" + html(c) + "</th>";
  page += "</tr>\n";
  for (const Row& r : rows) {
    const std::string folder = html(r.folder.string());
    page += "<tr><td>";
    if (r.snapshot)
      page += "<a href=\"" + folder + "/snapshot.png\"><img class=\"thumb\" src=\"" + folder +
              "/snapshot.png\" alt=\"snapshot\"></a>";
    page += "</td><td class=\"t\"><a href=\"" + folder + "/report.json\">" + html(r.session) +
            "</a></td><td class=\"t\">" + html(r.label) + "</td>";
    for (const auto& k : sweepKeys)
      page += "<td>" + html(r.sweep.contains(k) ? cellText(r.sweep[k]) : "") + "</td>";
    for (const auto& c : columns) page += "<td>" + html(cellText(value(r, c))) + "</td>";
    page += "</tr>\n";
  }
  page += "</table>\n</body></html>\n";
  writeAtomically(dir / "summary.html", page);
  return result;
}

}  // namespace actuate
