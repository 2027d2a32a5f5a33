#include "io/ResultReader.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "io/CsvReader.h"
#include "model/Error.h"

namespace actuate {

namespace {

bool blank(std::string_view s) { return s.find_first_not_of(" \t") == std::string_view::npos; }

// One scalar property of the PLY vertex element.
struct PlyProperty {
  std::string name;
  char kind = 'f';         // 'i' signed, 'u' unsigned, 'f' floating
  std::size_t size = 4;    // bytes
  std::size_t offset = 0;  // within a binary vertex record
};

bool plyType(const std::string& t, PlyProperty& p) {
  static const std::map<std::string, std::pair<char, std::size_t>> types = {
      {"char", {'i', 1}},  {"int8", {'i', 1}},    {"uchar", {'u', 1}},  {"uint8", {'u', 1}},
      {"short", {'i', 2}}, {"int16", {'i', 2}},   {"ushort", {'u', 2}}, {"uint16", {'u', 2}},
      {"int", {'i', 4}},   {"int32", {'i', 4}},   {"uint", {'u', 4}},   {"uint32", {'u', 4}},
      {"float", {'f', 4}}, {"float32", {'f', 4}}, {"double", {'f', 8}}, {"float64", {'f', 8}}};
  const auto it = types.find(t);
  if (it == types.end()) return false;
  p.kind = it->second.first;
  p.size = it->second.second;
  return true;
}

// Little-endian bytes to a double (the hosts this builds for are little-endian, as the file).
double decode(const char* at, const PlyProperty& p) {
  auto get = [&](auto v) {
    std::memcpy(&v, at, sizeof v);
    return static_cast<double>(v);
  };
  switch (p.kind) {
    case 'i':
      return p.size == 1   ? get(std::int8_t{})
             : p.size == 2 ? get(std::int16_t{})
                           : get(std::int32_t{});
    case 'u':
      return p.size == 1   ? get(std::uint8_t{})
             : p.size == 2 ? get(std::uint16_t{})
                           : get(std::uint32_t{});
    default:
      return p.size == 4 ? get(float{}) : get(double{});
  }
}

}  // namespace

DetectionResult readEventsCsv(const Session& session, const std::filesystem::path& file) {
  CsvReader csv(file);
  auto need = [&](const std::string& name) {
    const int c = csv.column(name);
    if (c < 0) csv.failHeader(name, "missing column");
    return c;
  };
  const int trialCol = need("trial"), actuatedCol = need("actuated"),
            timeCol = need("actuation_time");
  std::vector<int> touchCols;
  for (const auto& a : session.arrays) touchCols.push_back(need("touch_" + a.name));
  // Where the values came from (issue 17): all of these columns or none (a file written before
  // annotations existed, read as all detected and none excluded).
  const bool sources = csv.column("actuated_source") >= 0;
  const int actuatedSourceCol = sources ? need("actuated_source") : -1;
  const int excludedCol = sources ? need("excluded") : -1;
  std::vector<int> touchSourceCols;
  if (sources)
    for (const auto& a : session.arrays)
      touchSourceCols.push_back(need("touch_" + a.name + "_source"));
  auto manual = [&](int col) {
    const std::string_view v = csv.field(col);
    if (v != "manual" && v != "detected") csv.fail(col, "expected manual or detected");
    return v == "manual";
  };
  DetectionResult result;
  while (csv.next()) {
    TrialDetection t;
    const long long trial = csv.integer(trialCol);
    if (trial < 0 || trial > std::numeric_limits<int>::max())
      csv.fail(trialCol, "expected a trial number from 0 to " +
                             std::to_string(std::numeric_limits<int>::max()));
    t.trial = static_cast<int>(trial);
    const long long actuated = csv.integer(actuatedCol);
    if (actuated != 0 && actuated != 1) csv.fail(actuatedCol, "expected 0 or 1");
    t.actuated = actuated == 1;
    if (t.actuated) t.actuationTime = csv.number(timeCol);
    for (std::size_t a = 0; a < touchCols.size(); ++a) {
      ArrayTouch touch;
      touch.array = static_cast<int>(a);
      touch.touched = !blank(csv.field(touchCols[a]));
      if (touch.touched) touch.time = csv.number(touchCols[a]);
      t.touches.push_back(touch);
    }
    t.touchManual.assign(touchCols.size(), 0);
    if (sources) {
      t.actuatedManual = manual(actuatedSourceCol);
      for (std::size_t a = 0; a < touchSourceCols.size(); ++a)
        t.touchManual[a] = manual(touchSourceCols[a]) ? 1 : 0;
      const long long excluded = csv.integer(excludedCol);
      if (excluded != 0 && excluded != 1) csv.fail(excludedCol, "expected 0 or 1");
      t.excluded = excluded == 1;
    }
    result.trials.push_back(std::move(t));
  }
  return result;
}

namespace {

// The vertex element of a PLY file as columns of doubles, by property name. `what` names the
// kind of cloud in messages ("density cloud"). Every name of `required` must be a property.
struct PlyColumns {
  std::size_t count = 0;
  std::map<std::string, std::vector<double>> columns;
  const std::vector<double>* find(const std::string& n) const {
    const auto it = columns.find(n);
    return it == columns.end() ? nullptr : &it->second;
  }
};

PlyColumns readPlyVertices(const std::filesystem::path& file, const char* what,
                           const std::vector<std::string>& required) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(name, 0, "", std::string("cannot open the ") + what);
  std::string line;
  long lineNo = 0;
  auto fail = [&](const std::string& problem) -> void {
    throw FileError(name, lineNo, "", problem);
  };
  lineNo = 1;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r")) fail("not a PLY file");
  bool binary = false, inVertex = false, seenVertex = false;
  std::size_t count = 0, stride = 0;
  std::vector<PlyProperty> props;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "end_header") break;
    if (word == "format") {
      std::string f;
      words >> f;
      if (f == "binary_little_endian")
        binary = true;
      else if (f != "ascii")
        fail("format " + f + " is not read (binary_little_endian or ascii)");
    } else if (word == "element") {
      std::string element;
      words >> element;
      inVertex = element == "vertex";
      if (inVertex) {
        if (!(words >> count)) fail("the vertex element has no count");
        seenVertex = true;
      } else if (!seenVertex) {
        fail("element " + element + " comes before the vertices");
      }
    } else if (word == "property" && inVertex) {
      PlyProperty p;
      std::string type;
      words >> type >> p.name;
      if (type == "list") fail("list property in the vertex element");
      if (!plyType(type, p)) fail("unknown property type " + type);
      p.offset = stride;
      stride += p.size;
      props.push_back(p);
    }
  }
  if (!in) throw FileError(name, lineNo, "", "the header has no end_header line");
  if (!seenVertex) throw FileError(name, 0, "", "no vertex element");
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < props.size(); ++i) index[props[i].name] = i;
  for (const auto& r : required)
    if (index.find(r) == index.end())
      throw FileError(name, 0, r, std::string("missing vertex property (not a ") + what + "?)");

  PlyColumns out;
  out.count = count;
  std::vector<std::vector<double>*> cols;
  for (const auto& p : props) cols.push_back(&out.columns[p.name]);
  std::vector<char> record(stride);
  // Columns grow as the records arrive: a header that claims more vertices than the file holds
  // costs no memory before the shortfall is found.
  for (std::size_t v = 0; v < count; ++v) {
    if (binary) {
      if (!in.read(record.data(), static_cast<std::streamsize>(stride)))
        throw FileError(
            name, 0, "",
            "ends after " + std::to_string(v) + " of " + std::to_string(count) + " vertices");
      for (std::size_t i = 0; i < props.size(); ++i)
        cols[i]->push_back(decode(record.data() + props[i].offset, props[i]));
    } else {
      for (std::size_t i = 0; i < props.size(); ++i) {
        std::string token;
        if (!(in >> token))
          throw FileError(name, 0, props[i].name, "ends at vertex " + std::to_string(v));
        // strtod reads "nan", which ASCII PLY writers use for undefined values.
        char* end = nullptr;
        const double value = std::strtod(token.c_str(), &end);
        if (end == token.c_str() || *end)
          throw FileError(name, 0, props[i].name,
                          "'" + token + "' is not a number (vertex " + std::to_string(v) + ")");
        cols[i]->push_back(value);
      }
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> positions(const PlyColumns& c) {
  const auto &x = *c.find("x"), &y = *c.find("y"), &z = *c.find("z");
  std::vector<Eigen::Vector3d> p(c.count);
  for (std::size_t i = 0; i < c.count; ++i) p[i] = {x[i], y[i], z[i]};
  return p;
}

// A property that holds whole numbers (trial, array, counts) as an int. Converting a double out of
// int's range is undefined behaviour, so the value is checked first (the fuzzer's 7e223).
std::vector<int> integers(const std::vector<double>& values, const char* name,
                          const std::filesystem::path& file) {
  std::vector<int> out;
  out.reserve(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (!(v >= 0 && v <= std::numeric_limits<int>::max() && v == std::floor(v)))
      throw FileError(file.string(), 0, "vertex " + std::to_string(i) + ": " + name,
                      "expected a whole number from 0 to " +
                          std::to_string(std::numeric_limits<int>::max()) + ", not " +
                          std::to_string(v));
    out.push_back(static_cast<int>(v));
  }
  return out;
}

}  // namespace

DensityCloud readDensityCloudPly(const std::filesystem::path& file) {
  const PlyColumns c =
      readPlyVertices(file, "density cloud", {"x", "y", "z", "F", "n_plus", "n_minus"});
  DensityCloud cloud;
  cloud.points = positions(c);
  cloud.F = *c.find("F");
  cloud.nPlus = integers(*c.find("n_plus"), "n_plus", file);
  cloud.nMinus = integers(*c.find("n_minus"), "n_minus", file);
  if (const auto* e = c.find("evidence")) cloud.evidence = integers(*e, "evidence", file);
  if (const auto* s = c.find("F_spread")) cloud.spread = *s;
  // Normals under either of the usual names (ours are nx ny nz).
  for (const auto& names : {std::array<const char*, 3>{"nx", "ny", "nz"},
                            std::array<const char*, 3>{"normal_x", "normal_y", "normal_z"}}) {
    const auto *nx = c.find(names[0]), *ny = c.find(names[1]), *nz = c.find(names[2]);
    if (!nx || !ny || !nz) continue;
    cloud.normals.resize(c.count);
    for (std::size_t i = 0; i < c.count; ++i) cloud.normals[i] = {(*nx)[i], (*ny)[i], (*nz)[i]};
    break;
  }
  return cloud;
}

EventCloud readEventCloudPly(const std::filesystem::path& file) {
  const PlyColumns c = readPlyVertices(file, "point cloud", {"x", "y", "z"});
  EventCloud cloud;
  cloud.points = positions(c);
  if (const auto* t = c.find("trial")) cloud.trial = integers(*t, "trial", file);
  if (const auto* a = c.find("array")) cloud.array = integers(*a, "array", file);
  return cloud;
}

}  // namespace actuate
