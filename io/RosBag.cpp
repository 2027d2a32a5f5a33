#include "io/RosBag.h"

#include "io/IsolatedRead.h"

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/query.h>
#include <rosbag/view.h>
#include <ros/serialization.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <functional>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>
#include <unordered_map>

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "RosBag.cpp copies ROS's little-endian fields as they are: a big-endian host needs swaps"
#endif

namespace actuate {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// RosValue

const RosValue* RosValue::field(const std::string& name) const {
  if (kind != Kind::Message) return nullptr;
  for (std::size_t i = 0; i < names.size() && i < items.size(); ++i)
    if (names[i] == name) return &items[i];
  return nullptr;
}

const RosValue* RosValue::at(const std::string& path) const {
  const RosValue* v = this;
  std::size_t start = 0;
  while (v && start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    v = v->field(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return v;
}

std::optional<std::vector<double>> RosValue::asNumbers() const {
  switch (kind) {
    case Kind::Number:
      return std::vector<double>{number};
    case Kind::Numbers:
      return numbers;
    case Kind::Bytes:
      return std::vector<double>(bytes.begin(), bytes.end());
    case Kind::List: {
      std::vector<double> out;
      out.reserve(items.size());
      for (const RosValue& item : items) {
        if (item.kind != Kind::Number) return std::nullopt;
        out.push_back(item.number);
      }
      return out;
    }
    default:
      return std::nullopt;
  }
}

std::string formatRosTime(std::int64_t ns) {
  const bool negative = ns < 0;
  // The magnitude as unsigned: -INT64_MIN does not fit an int64.
  const std::uint64_t m = negative ? ~static_cast<std::uint64_t>(ns) + 1 : static_cast<std::uint64_t>(ns);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(m / 1000000000ULL),
                static_cast<unsigned long long>(m % 1000000000ULL));
  return buf;
}

namespace {

// ---------------------------------------------------------------------------------------------
// Message definitions, parsed from the text each connection stores (what `gendeps --cat` writes:
// the type's own fields, then every type it uses after a line of '=' and "MSG: pkg/Type").

enum class Prim {
  None, Bool, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64,
  String, Time, Duration
};

std::size_t primSize(Prim p) {
  switch (p) {
    case Prim::Bool: case Prim::Int8: case Prim::UInt8: return 1;
    case Prim::Int16: case Prim::UInt16: return 2;
    case Prim::Int32: case Prim::UInt32: case Prim::Float32: return 4;
    case Prim::String: return 4;  // its length; the characters may be none
    case Prim::Int64: case Prim::UInt64: case Prim::Float64: case Prim::Time: case Prim::Duration:
      return 8;
    case Prim::None: break;
  }
  return 0;
}

bool numericPrim(Prim p) { return p != Prim::None && p != Prim::String && p != Prim::Time && p != Prim::Duration; }

Prim builtin(const std::string& t) {
  static const std::map<std::string, Prim> table = {
      {"bool", Prim::Bool},       {"int8", Prim::Int8},       {"uint8", Prim::UInt8},
      {"int16", Prim::Int16},     {"uint16", Prim::UInt16},   {"int32", Prim::Int32},
      {"uint32", Prim::UInt32},   {"int64", Prim::Int64},     {"uint64", Prim::UInt64},
      {"float32", Prim::Float32}, {"float64", Prim::Float64}, {"string", Prim::String},
      {"time", Prim::Time},       {"duration", Prim::Duration},
      // ROS's deprecated aliases: byte is int8, char is uint8.
      {"byte", Prim::Int8},       {"char", Prim::UInt8}};
  const auto it = table.find(t);
  return it == table.end() ? Prim::None : it->second;
}

struct MsgType;

struct FieldDef {
  std::string name, typeText;  // typeText as written ("Header", "float64[3]")
  Prim prim = Prim::None;
  const MsgType* msg = nullptr;  // when not a builtin
  enum class Array { No, Fixed, Variable } array = Array::No;
  std::uint32_t fixedLength = 0;
  bool bytes = false;  // uint8[], char[], byte[]: kept raw
};

struct MsgType {
  std::string name;
  std::vector<FieldDef> fields;
  std::size_t minSize = 0;  // the fewest bytes a message of the type takes
  int headerField = -1;     // a std_msgs/Header first, or one named "header"
};

struct Definition {
  std::string error;  // why the text does not give a type (then root is null)
  const MsgType* root = nullptr;
  std::vector<std::unique_ptr<MsgType>> types;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool validName(const std::string& s, bool slash) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && !(slash && c == '/')) return false;
  return !slash || std::count(s.begin(), s.end(), '/') <= 1;
}

struct RawField {
  std::string name, typeText, base;
  FieldDef::Array array = FieldDef::Array::No;
  std::uint32_t fixedLength = 0;
};

// Parses one section's lines into fields; throws std::string on a line that is not one.
std::vector<RawField> parseSection(const std::vector<std::string>& lines, const std::string& type) {
  std::vector<RawField> out;
  for (const std::string& raw : lines) {
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const auto space = line.find_first_of(" \t");
    if (space == std::string::npos)
      throw "in " + type + ", the line \"" + line + "\" is not a field (type and name)";
    RawField f;
    f.typeText = line.substr(0, space);
    const std::string rest = trim(line.substr(space));
    const std::string beforeComment = rest.substr(0, rest.find('#'));
    if (beforeComment.find('=') != std::string::npos) continue;  // a constant: no bytes
    f.name = trim(beforeComment);
    if (!validName(f.name, false))
      throw "in " + type + ", the line \"" + line + "\" is not a field (type and name)";
    f.base = f.typeText;
    const auto bracket = f.typeText.find('[');
    if (bracket != std::string::npos) {
      if (f.typeText.back() != ']')
        throw "in " + type + ", field " + f.name + ": \"" + f.typeText + "\" is not a type";
      f.base = f.typeText.substr(0, bracket);
      const std::string n = f.typeText.substr(bracket + 1, f.typeText.size() - bracket - 2);
      if (n.empty()) {
        f.array = FieldDef::Array::Variable;
      } else {
        if (n.size() > 9 || n.find_first_not_of("0123456789") != std::string::npos)
          throw "in " + type + ", field " + f.name + ": \"" + f.typeText + "\" is not a type";
        f.array = FieldDef::Array::Fixed;
        f.fixedLength = static_cast<std::uint32_t>(std::stoul(n));
      }
    }
    if (!validName(f.base, true))
      throw "in " + type + ", field " + f.name + ": \"" + f.typeText + "\" is not a type";
    out.push_back(std::move(f));
  }
  return out;
}

bool separatorLine(const std::string& line) {
  const std::string t = trim(line);
  return t.size() >= 3 && t.find_first_not_of('=') == std::string::npos;
}

std::string packageOf(const std::string& type) {
  const auto slash = type.find('/');
  return slash == std::string::npos ? std::string() : type.substr(0, slash);
}

std::size_t saturatingMul(std::size_t a, std::size_t b) {
  if (a != 0 && b > std::numeric_limits<std::size_t>::max() / a) return std::numeric_limits<std::size_t>::max();
  return a * b;
}
std::size_t saturatingAdd(std::size_t a, std::size_t b) {
  return a > std::numeric_limits<std::size_t>::max() - b ? std::numeric_limits<std::size_t>::max() : a + b;
}

std::unique_ptr<Definition> parseDefinition(const std::string& rootType, const std::string& text) {
  auto def = std::make_unique<Definition>();
  try {
    // Sections: the root's lines, then "MSG: pkg/Type" sections.
    std::vector<std::pair<std::string, std::vector<std::string>>> sections{{rootType, {}}};
    std::istringstream in(text);
    std::string line;
    bool expectName = false;
    while (std::getline(in, line)) {
      if (separatorLine(line)) {
        expectName = true;
        continue;
      }
      if (expectName) {
        const std::string t = trim(line);
        if (t.empty()) continue;
        if (t.compare(0, 4, "MSG:") != 0)
          throw "after a line of '=', \"" + t + "\" is not \"MSG: pkg/Type\"";
        const std::string name = trim(t.substr(4));
        if (!validName(name, true)) throw "\"" + t + "\" does not name a type";
        sections.push_back({name, {}});
        expectName = false;
        continue;
      }
      sections.back().second.push_back(line);
    }
    std::map<std::string, std::vector<RawField>> raw;
    for (const auto& [name, lines] : sections)
      if (!raw.count(name)) raw[name] = parseSection(lines, name);

    // Resolves types depth first, refusing cycles (a type that contains itself has no end).
    std::map<std::string, MsgType*> built;
    std::set<std::string> visiting;
    std::function<MsgType*(const std::string&, const std::string&)> build =
        [&](const std::string& name, const std::string& usedBy) -> MsgType* {
      if (auto it = built.find(name); it != built.end()) return it->second;
      const auto r = raw.find(name);
      if (r == raw.end())
        throw "type " + name + (usedBy.empty() ? "" : " (used by " + usedBy + ")") +
            " has no definition in the bag";
      if (!visiting.insert(name).second) throw "type " + name + " contains itself";
      auto type = std::make_unique<MsgType>();
      type->name = name;
      for (const RawField& rf : r->second) {
        FieldDef f;
        f.name = rf.name;
        f.typeText = rf.typeText;
        f.array = rf.array;
        f.fixedLength = rf.fixedLength;
        f.prim = builtin(rf.base);
        std::size_t elementMin = primSize(f.prim);
        if (f.prim == Prim::None) {
          std::string full = rf.base;
          if (full == "Header") full = "std_msgs/Header";
          else if (full.find('/') == std::string::npos) full = packageOf(name) + "/" + full;
          // A bare name of another package's section (old bags) when the package guess misses.
          if (!raw.count(full) && rf.base.find('/') == std::string::npos) {
            for (const auto& [candidate, fields] : raw)
              if (candidate.size() > rf.base.size() &&
                  candidate.compare(candidate.size() - rf.base.size() - 1, std::string::npos,
                                    "/" + rf.base) == 0) {
                full = candidate;
                break;
              }
          }
          f.msg = build(full, name + "." + rf.name);
          elementMin = f.msg->minSize;
        }
        f.bytes = f.array != FieldDef::Array::No &&
                  (rf.base == "uint8" || rf.base == "char" || rf.base == "byte");
        if (f.array != FieldDef::Array::No && f.msg && f.msg->minSize == 0)
          throw "in " + name + ", field " + f.name + " is an array of " + f.msg->name +
              ", which has no fields";
        std::size_t size = elementMin;
        if (f.array == FieldDef::Array::Variable) size = 4;
        if (f.array == FieldDef::Array::Fixed) size = saturatingMul(elementMin, f.fixedLength);
        type->minSize = saturatingAdd(type->minSize, size);
        type->fields.push_back(std::move(f));
      }
      for (std::size_t i = 0; i < type->fields.size(); ++i) {
        const FieldDef& f = type->fields[i];
        if (f.array == FieldDef::Array::No && f.msg && f.msg->name == "std_msgs/Header" &&
            (i == 0 || f.name == "header")) {
          type->headerField = static_cast<int>(i);
          break;
        }
      }
      visiting.erase(name);
      MsgType* out = type.get();
      built[name] = out;
      def->types.push_back(std::move(type));
      return out;
    };
    def->root = build(rootType, "");
    // std_msgs/Header must be what ROS says it is for its stamp to be read as one.
    for (const auto& t : def->types)
      if (t->name == "std_msgs/Header" &&
          (t->fields.size() < 2 || t->fields[1].prim != Prim::Time || t->fields[1].array != FieldDef::Array::No))
        throw std::string("std_msgs/Header has no time stamp as its second field");
  } catch (const std::string& problem) {
    def->error = problem;
    def->root = nullptr;
    def->types.clear();
  }
  return def;
}

void listFields(const MsgType& type, const std::string& prefix, std::vector<std::string>& numeric,
                std::vector<std::string>& strings) {
  for (const FieldDef& f : type.fields) {
    const std::string path = prefix + f.name;
    if (f.msg) {
      listFields(*f.msg, path + (f.array != FieldDef::Array::No ? "[]." : "."), numeric, strings);
    } else if (numericPrim(f.prim)) {
      numeric.push_back(path);
    } else if (f.prim == Prim::String) {
      strings.push_back(path);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Decoding: bounds-checked against the message's bytes. Lengths come from the file, so each is
// held against the bytes left before anything is allocated for it.

struct DecodeFailure {
  std::string path, problem;
};

class Decoder {
 public:
  Decoder(const std::uint8_t* data, std::size_t size) : begin_(data), p_(data), end_(data + size) {}

  void message(const MsgType& type, RosValue& out) {
    out.kind = RosValue::Kind::Message;
    out.names.reserve(type.fields.size());
    out.items.resize(type.fields.size());
    for (std::size_t i = 0; i < type.fields.size(); ++i) {
      const FieldDef& f = type.fields[i];
      out.names.push_back(f.name);
      path_.push_back({&f.name, -1});
      field(f, out.items[i]);
      path_.pop_back();
    }
  }

  void finish() {
    if (p_ != end_)
      fail(std::to_string(end_ - p_) + " bytes are left over after the last field (the message is " +
           std::to_string(end_ - begin_) + " bytes): it does not match its definition");
  }

 private:
  struct Step {
    const std::string* name;
    long index;
  };

  [[noreturn]] void fail(const std::string& problem) const {
    std::string path;
    for (const Step& s : path_) {
      if (s.name) {
        if (!path.empty()) path += '.';
        path += *s.name;
      } else {
        path += "[" + std::to_string(s.index) + "]";
      }
    }
    throw DecodeFailure{path, problem};
  }

  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }

  void need(std::size_t n, const char* what) const {
    if (n > left())
      fail(std::string(what) + " needs " + std::to_string(n) + " bytes but only " +
           std::to_string(left()) + " of the message's " + std::to_string(end_ - begin_) +
           " are left: the message does not match its definition");
  }

  template <typename T>
  T raw() {
    T v;
    std::memcpy(&v, p_, sizeof v);
    p_ += sizeof v;
    return v;
  }

  std::uint32_t count(const FieldDef& f, std::size_t elementMin) {
    std::uint32_t n = f.fixedLength;
    if (f.array == FieldDef::Array::Variable) {
      need(4, "the array's length");
      n = raw<std::uint32_t>();
    }
    if (elementMin > 0 && n > left() / elementMin)
      fail("an array of " + std::to_string(n) + " elements of at least " + std::to_string(elementMin) +
           " bytes each, but only " + std::to_string(left()) + " bytes of the message's " +
           std::to_string(end_ - begin_) + " are left: the message does not match its definition");
    return n;
  }

  double number(Prim p) {
    switch (p) {
      case Prim::Bool: return raw<std::uint8_t>() != 0 ? 1.0 : 0.0;
      case Prim::Int8: return raw<std::int8_t>();
      case Prim::UInt8: return raw<std::uint8_t>();
      case Prim::Int16: return raw<std::int16_t>();
      case Prim::UInt16: return raw<std::uint16_t>();
      case Prim::Int32: return raw<std::int32_t>();
      case Prim::UInt32: return raw<std::uint32_t>();
      case Prim::Int64: return static_cast<double>(raw<std::int64_t>());
      case Prim::UInt64: return static_cast<double>(raw<std::uint64_t>());
      case Prim::Float32: return raw<float>();
      case Prim::Float64: return raw<double>();
      default: return 0;
    }
  }

  void scalar(const FieldDef& f, RosValue& out) {
    if (f.msg) {
      message(*f.msg, out);
      return;
    }
    switch (f.prim) {
      case Prim::String: {
        out.kind = RosValue::Kind::String;
        need(4, "the string's length");
        const std::uint32_t n = raw<std::uint32_t>();
        if (n > left())
          fail("a string of " + std::to_string(n) + " bytes, but only " + std::to_string(left()) +
               " of the message's " + std::to_string(end_ - begin_) +
               " bytes are left: the message does not match its definition");
        out.text.assign(reinterpret_cast<const char*>(p_), n);
        p_ += n;
        return;
      }
      case Prim::Time:
      case Prim::Duration: {
        out.kind = RosValue::Kind::Time;
        need(8, f.prim == Prim::Time ? "a time" : "a duration");
        // time: uint32 seconds, uint32 nanoseconds; duration: both int32.
        if (f.prim == Prim::Time) {
          const std::int64_t secs = raw<std::uint32_t>(), nsecs = raw<std::uint32_t>();
          out.nanoseconds = secs * 1000000000LL + nsecs;
        } else {
          const std::int64_t secs = raw<std::int32_t>(), nsecs = raw<std::int32_t>();
          out.nanoseconds = secs * 1000000000LL + nsecs;
        }
        return;
      }
      default:
        out.kind = RosValue::Kind::Number;
        need(primSize(f.prim), "a number");
        out.number = number(f.prim);
    }
  }

  void field(const FieldDef& f, RosValue& out) {
    if (f.array == FieldDef::Array::No) {
      scalar(f, out);
      return;
    }
    const std::size_t elementMin = f.msg ? f.msg->minSize : primSize(f.prim);
    const std::uint32_t n = count(f, elementMin);
    if (f.bytes) {
      out.kind = RosValue::Kind::Bytes;
      out.bytes.assign(p_, p_ + n);
      p_ += n;
      return;
    }
    if (!f.msg && numericPrim(f.prim)) {
      out.kind = RosValue::Kind::Numbers;
      out.numbers.resize(n);
      if (f.prim == Prim::Float64) {
        std::memcpy(out.numbers.data(), p_, std::size_t(n) * 8);
        p_ += std::size_t(n) * 8;
      } else {
        for (std::uint32_t i = 0; i < n; ++i) out.numbers[i] = number(f.prim);
      }
      return;
    }
    out.kind = RosValue::Kind::List;
    out.items.resize(n);
    FieldDef element = f;
    element.array = FieldDef::Array::No;
    for (std::uint32_t i = 0; i < n; ++i) {
      path_.push_back({nullptr, static_cast<long>(i)});
      scalar(element, out.items[i]);
      path_.pop_back();
    }
  }

  const std::uint8_t* begin_;
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  std::vector<Step> path_;
};

std::int64_t toNs(const ros::Time& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000LL + static_cast<std::int64_t>(t.nsec);
}

// The bag's first bytes, checked before librosbag sees the file, so that each refusal says what
// is wrong in words (librosbag's own messages are terse, and its version 1.2 reader is not one we
// test). Returns nothing; throws FileError.
void checkBagFile(const fs::path& bag) {
  const std::string name = bag.string();
  std::error_code ec;
  if (!fs::exists(bag, ec)) throw FileError(name, 0, "", "no such file");
  if (!fs::is_regular_file(bag, ec)) throw FileError(name, 0, "", "not a regular file");
  const auto size = fs::file_size(bag, ec);
  std::ifstream in(bag, std::ios::binary);
  if (!in || ec) throw FileError(name, 0, "", "cannot be read");
  if (size == 0) throw FileError(name, 0, "", "the file is empty, not a ROS bag");
  std::string magic(13, '\0');
  in.read(magic.data(), 13);
  magic.resize(static_cast<std::size_t>(in.gcount()));
  if (magic.compare(0, 9, "#ROSBAG V") != 0)
    throw FileError(name, 0, "", "not a ROS bag (it does not start with \"#ROSBAG V\")");
  if (magic != "#ROSBAG V2.0\n") {
    const std::string version = magic.substr(9, magic.find('\n') == std::string::npos
                                                     ? std::string::npos
                                                     : magic.find('\n') - 9);
    throw FileError(name, 0, "",
                    "a ROS bag of version " + version +
                        "; only version 2.0 (every bag since ROS Groovy, 2012) is read");
  }
  // The bag header record: header length, then name=value fields, of which index_pos says where
  // the index (connections and chunk infos, written last) begins.
  std::uint32_t headerLength = 0;
  in.read(reinterpret_cast<char*>(&headerLength), 4);
  if (!in || headerLength > 4096 || headerLength + 17ULL > size)
    throw FileError(name, 0, "", "the bag's header record is cut short or damaged (truncated?)");
  std::string header(headerLength, '\0');
  in.read(header.data(), headerLength);
  std::optional<std::uint64_t> indexPos;
  for (std::size_t pos = 0; pos + 4 <= header.size();) {
    std::uint32_t len = 0;
    std::memcpy(&len, header.data() + pos, 4);
    pos += 4;
    if (len > header.size() - pos) break;
    const std::string field = header.substr(pos, len);
    pos += len;
    if (field.compare(0, 10, "index_pos=") == 0 && field.size() == 18) {
      std::uint64_t v = 0;
      std::memcpy(&v, field.data() + 10, 8);
      indexPos = v;
    }
  }
  if (!indexPos) throw FileError(name, 0, "", "the bag's header record has no index position");
  if (*indexPos == 0)
    throw FileError(name, 0, "",
                    "the bag is not indexed (its recorder was stopped before closing it): run "
                    "`rosbag reindex " + bag.filename().string() + "` first");
  if (*indexPos >= size)
    throw FileError(name, 0, "",
                    "the bag is truncated: its index should start at byte " + std::to_string(*indexPos) +
                        " but the file has " + std::to_string(size) +
                        " bytes (run `rosbag reindex " + bag.filename().string() +
                        "` to recover the messages it holds)");
}


// ---------------------------------------------------------------------------------------------
// librosbag runs in a child process (io/IsolatedRead.h): fuzzing found that it reads past its
// buffers (ros::Header::parse trusts the field lengths of a record header) and allocates what a
// damaged length says (2 GB and more) on files that pass every check above. In the child such a
// file is one refused bag. The child hands back the connections and the raw bytes of each
// message; the decoding against the definitions, where the lengths are checked, is ours and runs
// here.

struct ConnectionRecord {
  std::string topic, datatype, md5, definition;
};

struct TopicRecord {
  std::string topic;
  std::uint64_t count = 0, bytes = 0;
  std::int64_t firstNs = 0, lastNs = 0;
};

void appendString(std::string& out, const std::string& s) {
  detail::appendValue(out, static_cast<std::uint64_t>(s.size()));
  detail::appendBytes(out, s.data(), s.size());
}

std::string readString(detail::ByteReader& in) {
  const auto n = in.value<std::uint64_t>();
  if (n > in.remaining()) in.read(nullptr, n);  // throws: truncated
  std::string s(n, '\0');
  in.read(s.data(), n);
  return s;
}

[[noreturn]] void libraryError(const std::string& bag, const std::string& doing, const std::string& what) {
  throw FileError(bag, 0, "", doing + ": " + what + " (a damaged or truncated bag; `rosbag reindex` may recover it)");
}

// Opens the bag in the child and runs `body` on it; librosbag's exceptions become FileErrors
// there (runIsolated carries an Error's text back).
void onOpenedBag(const std::string& bag, const char* doing, const std::function<void(rosbag::Bag&)>& body) {
  try {
    rosbag::Bag b;
    b.open(bag, rosbag::bagmode::Read);
    body(b);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    libraryError(bag, std::string("librosbag cannot ") + doing, e.what());
  } catch (...) {
    libraryError(bag, std::string("librosbag cannot ") + doing, "an unknown error");
  }
}

// The child's deadline: 10 minutes, and 1 s more per MB of bag (a lab's 20 GB bag reads for
// longer than 10 minutes, and shows its progress meanwhile; slower than 1 MB/s is stuck).
double readTimeout(const fs::path& bag) {
  std::error_code ec;
  const auto bytes = fs::file_size(bag, ec);
  return 600.0 + (ec ? 0.0 : static_cast<double>(bytes) / 1e6);
}

}  // namespace

struct RosBag::Impl {
  fs::path path;
  struct Connection {
    ConnectionRecord record;
    std::unique_ptr<Definition> definition;
  };
  std::vector<Connection> connections;
  std::vector<TopicRecord> topics;  // sorted by name
  std::int64_t beginNs = 0, endNs = 0;
};

RosBag::RosBag(const fs::path& bag) : impl_(new Impl) {
  std::unique_ptr<Impl> impl(impl_);
  impl->path = bag;
  checkBagFile(bag);
  const std::string name = bag.string();
  detail::IsolationOptions options;
  options.timeoutSeconds = readTimeout(bag);
  const std::string bytes = detail::runIsolated(name, "librosbag", [&](const detail::ChildProgress&) {
    std::string out;
    onOpenedBag(name, "open it", [&](rosbag::Bag& b) {
      rosbag::View all(b);
      const auto connections = all.getConnections();
      detail::appendValue(out, static_cast<std::uint64_t>(connections.size()));
      std::map<std::string, TopicRecord> topics;
      for (const rosbag::ConnectionInfo* c : connections) {
        appendString(out, c->topic);
        appendString(out, c->datatype);
        appendString(out, c->md5sum);
        appendString(out, c->msg_def);
        topics[c->topic].topic = c->topic;
      }
      // Counts, times and bytes per topic: the index gives the first two; the bytes need each
      // record's header (and, in a compressed bag, each chunk decompressed once).
      for (auto& [topic, t] : topics) {
        rosbag::View view(b, rosbag::TopicQuery(topic));
        t.count = view.size();
        if (t.count > 0) {
          t.firstNs = toNs(view.getBeginTime());
          t.lastNs = toNs(view.getEndTime());
        }
        for (const rosbag::MessageInstance& m : view) t.bytes += m.size();
      }
      detail::appendValue(out, static_cast<std::uint64_t>(topics.size()));
      for (const auto& [topic, t] : topics) {
        appendString(out, topic);
        detail::appendValue(out, t.count);
        detail::appendValue(out, t.bytes);
        detail::appendValue(out, t.firstNs);
        detail::appendValue(out, t.lastNs);
      }
      const bool any = all.size() > 0;
      detail::appendValue(out, any ? toNs(all.getBeginTime()) : std::int64_t(0));
      detail::appendValue(out, any ? toNs(all.getEndTime()) : std::int64_t(0));
    });
    return out;
  }, options);
  detail::ByteReader in(bytes, name);
  const auto connections = in.value<std::uint64_t>();
  for (std::uint64_t i = 0; i < connections; ++i) {
    Impl::Connection c;
    c.record.topic = readString(in);
    c.record.datatype = readString(in);
    c.record.md5 = readString(in);
    c.record.definition = readString(in);
    c.definition = parseDefinition(c.record.datatype, c.record.definition);
    impl->connections.push_back(std::move(c));
  }
  const auto topics = in.value<std::uint64_t>();
  for (std::uint64_t i = 0; i < topics; ++i) {
    TopicRecord t;
    t.topic = readString(in);
    t.count = in.value<std::uint64_t>();
    t.bytes = in.value<std::uint64_t>();
    t.firstNs = in.value<std::int64_t>();
    t.lastNs = in.value<std::int64_t>();
    impl->topics.push_back(std::move(t));
  }
  impl->beginNs = in.value<std::int64_t>();
  impl->endNs = in.value<std::int64_t>();
  impl.release();
}

RosBag::~RosBag() { delete impl_; }

const fs::path& RosBag::path() const { return impl_->path; }
std::int64_t RosBag::beginNs() const { return impl_->beginNs; }
std::int64_t RosBag::endNs() const { return impl_->endNs; }

std::vector<BagTopicInfo> RosBag::topics() const {
  std::vector<BagTopicInfo> out;
  for (const TopicRecord& t : impl_->topics) {
    BagTopicInfo info;
    info.topic = t.topic;
    info.count = t.count;
    info.bytes = t.bytes;
    info.firstNs = t.firstNs;
    info.lastNs = t.lastNs;
    for (const auto& c : impl_->connections) {
      if (c.record.topic != t.topic) continue;
      info.type = c.record.datatype;
      info.definition = c.record.definition;
      if (c.definition->root) {
        info.hasHeader = c.definition->root->headerField >= 0;
        listFields(*c.definition->root, "", info.numericFields, info.stringFields);
      }
      break;
    }
    out.push_back(std::move(info));
  }
  return out;
}

void RosBag::read(const std::vector<std::string>& topics,
                  const std::function<void(const RosMessage&)>& visit,
                  const BagProgress& progress) const {
  const std::string bagName = impl_->path.string();
  std::uint64_t total = 0;
  for (const std::string& t : topics) {
    const auto found = std::find_if(impl_->topics.begin(), impl_->topics.end(),
                                    [&](const TopicRecord& r) { return r.topic == t; });
    if (found != impl_->topics.end()) {
      total += found->bytes;
      continue;
    }
    std::string list;
    for (const TopicRecord& r : impl_->topics) list += (list.empty() ? "" : ", ") + r.topic;
    throw FileError(bagName, 0, t,
                    "the bag has no topic " + t + " (its topics: " + (list.empty() ? "none" : list) + ")");
  }
  // A definition that does not parse refuses its topic only when it is read.
  for (const auto& c : impl_->connections)
    if (!c.definition->root && std::find(topics.begin(), topics.end(), c.record.topic) != topics.end())
      throw FileError(bagName, 0, c.record.topic,
                      "the definition of " + c.record.datatype + " that the bag stores does not parse: " +
                          c.definition->error);
  if (topics.empty()) return;

  // Progress: the bytes of the messages decoded here, which follow the child's reading closely
  // (the pipe between them holds one block).
  std::uint64_t reported = 0;
  const auto report = [&](std::uint64_t done) {
    reported = std::max(reported, std::min(done, total));
    if (progress && !progress(reported, total)) throw Cancelled();
  };
  report(0);

  // The child sends its messages in blocks of whole records (connection, record time, size,
  // bytes), each decoded and freed here while the child reads on: neither process holds more
  // than a block of the bag (a bag larger than the child's memory limit imports too).
  constexpr std::size_t kBlock = 1 << 20;
  std::map<std::string, std::size_t> nextIndex;
  RosMessage msg;
  std::uint64_t decoded = 0, lastReport = 0;
  std::size_t visited = 0;  // records visited, over every child
  std::size_t seen = 0;     // records the present child has sent
  const auto damaged = [&]() -> void {
    throw FileError(bagName, 0, "", "the reading process sent back damaged messages");
  };
  const auto decodeBlock = [&](const char* block, std::size_t blockSize) {
    const std::uint8_t* p = reinterpret_cast<const std::uint8_t*>(block);
    const std::uint8_t* const end = p + blockSize;
    while (p < end) {
      std::uint32_t id = 0, size = 0;
      std::int64_t recordNs = 0;
      if (end - p < 16) damaged();
      std::memcpy(&id, p, 4);
      std::memcpy(&recordNs, p + 4, 8);
      std::memcpy(&size, p + 12, 4);
      p += 16;
      if (id >= impl_->connections.size() || size > static_cast<std::size_t>(end - p)) damaged();
      const std::uint8_t* data = p;
      p += size;
      // A child forked again (sanitizer builds) sends from the start: skip what was visited.
      if (seen++ < visited) continue;
      const auto& conn = impl_->connections[id];
      const Definition& def = *conn.definition;
      std::size_t& index = nextIndex[conn.record.topic];
      msg.topic = conn.record.topic;
      msg.type = conn.record.datatype;
      msg.index = index;
      msg.recordNs = recordNs;
      msg.headerStampNs.reset();
      msg.value = RosValue();
      try {
        Decoder decoder(data, size);
        decoder.message(*def.root, msg.value);
        decoder.finish();
      } catch (const DecodeFailure& f) {
        throw FileError(bagName, 0, f.path.empty() ? std::string("(message)") : f.path,
                        "topic " + msg.topic + ", message " + std::to_string(index) + " (recorded " +
                            formatRosTime(msg.recordNs) + ", type " + msg.type + "): " + f.problem);
      }
      if (def.root->headerField >= 0)
        msg.headerStampNs = msg.value.items[static_cast<std::size_t>(def.root->headerField)].items[1].nanoseconds;
      ++index;
      ++visited;
      visit(msg);
      decoded += size;
      if (decoded - lastReport >= (1u << 20)) {
        lastReport = decoded;
        report(decoded);
      }
    }
  };
  detail::StreamReceiver receiver;
  receiver.piece = decodeBlock;
  receiver.restart = [&]() { seen = 0; };

  detail::IsolationOptions options;
  options.timeoutSeconds = readTimeout(impl_->path);
  // Called every 100 ms while no block comes: a cancel is seen while librosbag seeks.
  options.progress = [&](double) { return !progress || progress(reported, total); };
  try {
    detail::runIsolatedStreaming(
        bagName, "librosbag",
        [&](const detail::ChildProgress&, const detail::ChildSend& send) {
          onOpenedBag(bagName, "read it", [&](rosbag::Bag& b) {
            // Connections are matched to the parent's list by their fields (the child's copy
            // of the bag is its own).
            std::map<std::tuple<std::string, std::string, std::string, std::string>, std::uint32_t> ids;
            for (std::size_t i = 0; i < impl_->connections.size(); ++i) {
              const auto& r = impl_->connections[i].record;
              ids.emplace(std::make_tuple(r.topic, r.datatype, r.md5, r.definition),
                          static_cast<std::uint32_t>(i));
            }
            rosbag::View view(b, rosbag::TopicQuery(topics));
            std::string out;
            out.reserve(kBlock + (1 << 16));
            for (const rosbag::MessageInstance& m : view) {
              const auto id = ids.find(std::make_tuple(m.getTopic(), m.getDataType(), m.getMD5Sum(),
                                                       m.getMessageDefinition()));
              if (id == ids.end())
                throw FileError(bagName, 0, m.getTopic(), "a message of a connection the index does not list");
              const std::uint32_t size = m.size();
              detail::appendValue(out, id->second);
              detail::appendValue(out, toNs(m.getTime()));
              detail::appendValue(out, size);
              const std::size_t at = out.size();
              out.resize(at + size);
              ros::serialization::OStream stream(reinterpret_cast<std::uint8_t*>(&out[at]), size);
              m.write(stream);
              if (out.size() >= kBlock) {
                send(out);
                out.clear();
              }
            }
            if (!out.empty()) send(out);
          });
        },
        receiver, options);
  } catch (const Cancelled&) {
    throw;
  } catch (const FileError&) {
    throw;
  } catch (const Error& e) {
    if (std::string(e.what()) == "cancelled") throw Cancelled();
    throw;
  }
  report(total);
}

}  // namespace actuate
