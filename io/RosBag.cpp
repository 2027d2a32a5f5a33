#include "io/RosBag.h"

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

}  // namespace

// ---------------------------------------------------------------------------------------------

struct RosBag::Impl {
  fs::path path;
  rosbag::Bag bag;
  struct Connection {
    const rosbag::ConnectionInfo* info;
    std::unique_ptr<Definition> definition;
  };
  std::vector<Connection> connections;
  // msg_def's address (stable while the bag is open) -> its connection, for read().
  std::unordered_map<const std::string*, const Connection*> byDefinition;
  std::vector<std::string> topicNames;  // sorted
  std::int64_t beginNs = 0, endNs = 0;

  [[noreturn]] void libraryError(const std::string& doing, const std::string& what) const {
    throw FileError(path.string(), 0, "",
                    doing + ": " + what +
                        " (a damaged or truncated bag; `rosbag reindex` may recover it)");
  }
};

RosBag::RosBag(const fs::path& bag) : impl_(new Impl) {
  std::unique_ptr<Impl> impl(impl_);
  impl->path = bag;
  checkBagFile(bag);
  try {
    impl->bag.open(bag.string(), rosbag::bagmode::Read);
    rosbag::View all(impl->bag);
    std::set<std::string> topics;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      Impl::Connection conn{c, parseDefinition(c->datatype, c->msg_def)};
      topics.insert(c->topic);
      impl->connections.push_back(std::move(conn));
    }
    for (const auto& c : impl->connections) impl->byDefinition[&c.info->msg_def] = &c;
    impl->topicNames.assign(topics.begin(), topics.end());
    if (all.size() > 0) {
      impl->beginNs = toNs(all.getBeginTime());
      impl->endNs = toNs(all.getEndTime());
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    impl->libraryError("librosbag cannot open it", e.what());
  } catch (...) {
    impl->libraryError("librosbag cannot open it", "an unknown error");
  }
  impl.release();
}

RosBag::~RosBag() { delete impl_; }

const fs::path& RosBag::path() const { return impl_->path; }
std::int64_t RosBag::beginNs() const { return impl_->beginNs; }
std::int64_t RosBag::endNs() const { return impl_->endNs; }

std::vector<BagTopicInfo> RosBag::topics() const {
  std::vector<BagTopicInfo> out;
  try {
    for (const std::string& topic : impl_->topicNames) {
      BagTopicInfo info;
      info.topic = topic;
      rosbag::View view(impl_->bag, rosbag::TopicQuery(topic));
      info.count = view.size();
      if (info.count > 0) {
        info.firstNs = toNs(view.getBeginTime());
        info.lastNs = toNs(view.getEndTime());
      }
      for (const auto& c : impl_->connections) {
        if (c.info->topic != topic) continue;
        info.type = c.info->datatype;
        info.definition = c.info->msg_def;
        if (c.definition->root) {
          info.hasHeader = c.definition->root->headerField >= 0;
          listFields(*c.definition->root, "", info.numericFields, info.stringFields);
        }
        break;
      }
      out.push_back(std::move(info));
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    impl_->libraryError("librosbag cannot list its topics", e.what());
  }
  return out;
}

void RosBag::read(const std::vector<std::string>& topics,
                  const std::function<void(const RosMessage&)>& visit,
                  const BagProgress& progress) const {
  const std::string bagName = impl_->path.string();
  for (const std::string& t : topics) {
    if (std::binary_search(impl_->topicNames.begin(), impl_->topicNames.end(), t)) continue;
    std::string list;
    for (const std::string& name : impl_->topicNames) list += (list.empty() ? "" : ", ") + name;
    throw FileError(bagName, 0, t,
                    "the bag has no topic " + t + " (its topics: " + (list.empty() ? "none" : list) + ")");
  }
  // A definition that does not parse refuses its topic only when it is read.
  for (const auto& c : impl_->connections)
    if (!c.definition->root && std::find(topics.begin(), topics.end(), c.info->topic) != topics.end())
      throw FileError(bagName, 0, c.info->topic,
                      "the definition of " + c.info->datatype + " that the bag stores does not parse: " +
                          c.definition->error);
  if (topics.empty()) return;

  std::map<std::string, std::size_t> nextIndex;
  std::vector<std::uint8_t> buffer;
  RosMessage msg;
  const rosbag::MessageInstance* current = nullptr;
  std::size_t currentIndex = 0;
  bool visiting = false;  // exceptions from the visitor pass through as they are
  auto fail = [&](const std::string& doing, const std::string& what) -> void {
    if (!current) impl_->libraryError(doing, what);
    throw FileError(bagName, 0, "",
                    "topic " + current->getTopic() + ", message " + std::to_string(currentIndex) +
                        " (recorded " + formatRosTime(toNs(current->getTime())) + "): " + doing + ": " +
                        what + " (a damaged bag)");
  };
  try {
    rosbag::View view(impl_->bag, rosbag::TopicQuery(topics));
    // Progress counts message bytes, so the sizes are summed first (only when asked: a pass
    // over the index that reads each record's header).
    std::uint64_t total = 0, done = 0, reported = 0;
    if (progress) {
      for (const rosbag::MessageInstance& m : view) total += m.size();
      if (!progress(0, total)) throw Cancelled();
    }
    for (auto it = view.begin(); it != view.end(); ++it) {
      const rosbag::MessageInstance& m = *it;
      current = &m;
      const std::string& topic = m.getTopic();
      std::size_t& index = nextIndex[topic];
      currentIndex = index;
      const auto found = impl_->byDefinition.find(&m.getMessageDefinition());
      if (found == impl_->byDefinition.end()) fail("reading it", "a message of no connection the index lists");
      const Definition& def = *found->second->definition;
      const std::uint32_t size = m.size();
      buffer.resize(size);
      ros::serialization::OStream stream(buffer.data(), size);
      m.write(stream);

      msg.topic = topic;
      msg.type = m.getDataType();
      msg.index = index;
      msg.recordNs = toNs(m.getTime());
      msg.headerStampNs.reset();
      msg.value = RosValue();
      try {
        Decoder decoder(buffer.data(), buffer.size());
        decoder.message(*def.root, msg.value);
        decoder.finish();
      } catch (const DecodeFailure& f) {
        throw FileError(bagName, 0, f.path.empty() ? std::string("(message)") : f.path,
                        "topic " + topic + ", message " + std::to_string(index) + " (recorded " +
                            formatRosTime(msg.recordNs) + ", type " + msg.type + "): " + f.problem);
      }
      if (def.root->headerField >= 0)
        msg.headerStampNs = msg.value.items[static_cast<std::size_t>(def.root->headerField)].items[1].nanoseconds;
      ++index;
      current = nullptr;
      visiting = true;
      visit(msg);
      visiting = false;
      done += size;
      if (progress && (done - reported >= (1u << 20) || done == total)) {
        reported = done;
        if (!progress(done, total)) throw Cancelled();
      }
    }
  } catch (const Error&) {
    throw;  // ours, the visitor's (its FileError, Cancelled) as they are
  } catch (const std::exception& e) {
    if (visiting) throw;
    fail("librosbag cannot read it", e.what());
  } catch (...) {
    if (visiting) throw;
    fail("librosbag cannot read it", "an unknown error");
  }
}

}  // namespace actuate
