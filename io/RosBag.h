#pragma once
// Reading ROS 1 bags (issue 18) through Debian's librosbag-storage, with messages decoded
// generically from the message definitions the bag stores with each connection: a lab's custom
// tactile message decodes without its headers or generated code.
//
// Times are kept as integer nanoseconds: a bag's epoch times (~1.7e9 s) hold only ~1e-7 s in a
// double, and poses must come through within 1e-9. Only differences from time zero become doubles.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "model/Error.h"

namespace actuate {

// What read() throws when its progress callback returns false. An Error whose text is
// "cancelled", as the project's other cancellable calls throw, so that callers catching Error
// and comparing the text keep working; a type of its own so that new callers need not compare.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

// One decoded value of a message: a primitive, a primitive array, or a nested message.
struct RosValue {
  enum class Kind {
    Number,    // bool, intN, uintN, floatN (an int64 beyond 2^53 rounds)
    String,    // string
    Time,      // time, duration: nanoseconds
    Bytes,     // uint8[], char[], byte[] (kept raw: audio payloads, images)
    Numbers,   // any other numeric array (int16[], float32[3], ...)
    List,      // arrays of strings, times or messages: `items`
    Message    // a (nested) message: `names[i]` is the field of `items[i]`
  };
  Kind kind = Kind::Number;
  double number = 0;
  std::int64_t nanoseconds = 0;
  std::string text;
  std::vector<std::uint8_t> bytes;
  std::vector<double> numbers;
  std::vector<RosValue> items;
  std::vector<std::string> names;

  // A message's field, or null.
  const RosValue* field(const std::string& name) const;
  // A dotted path inside nested messages ("header.stamp", "transform.translation.x"); null
  // where a step is missing or not a message.
  const RosValue* at(const std::string& path) const;
  // The value as numbers: a Number is one, Numbers and Bytes their elements, a List of Numbers
  // theirs. Empty optional when it is none of those (a string, a message).
  std::optional<std::vector<double>> asNumbers() const;
};

// One message as the importer sees it.
struct RosMessage {
  std::string topic, type;
  std::size_t index = 0;          // its place among its topic's messages, from 0
  std::int64_t recordNs = 0;      // the bag's record time
  std::optional<std::int64_t> headerStampNs;  // header.stamp when the type has a std_msgs/Header
  RosValue value;                 // Kind::Message
};

// What `import-bag --list` prints for one topic.
struct BagTopicInfo {
  std::string topic, type;
  std::size_t count = 0;
  std::uint64_t bytes = 0;  // its messages' serialized bytes (what read() reports progress in)
  std::int64_t firstNs = 0, lastNs = 0;  // record times
  bool hasHeader = false;
  // Dotted paths of the type's numeric fields and arrays ("data", "pressure", "header.seq"),
  // and of its string fields, from the stored definition: the choices a map can name.
  std::vector<std::string> numericFields, stringFields;
  std::string definition;  // the message definition the bag stores
};

// Reports (done, total) in bytes of messages read; returns false to cancel (then Cancelled is
// thrown).
using BagProgress = std::function<bool(std::uint64_t done, std::uint64_t total)>;

class RosBag {
 public:
  // Opens and indexes the bag. FileError naming the bag when it is missing, not a bag, of
  // another version, compressed with a codec that cannot be read, or truncated.
  explicit RosBag(const std::filesystem::path& bag);
  ~RosBag();
  RosBag(const RosBag&) = delete;
  RosBag& operator=(const RosBag&) = delete;

  const std::filesystem::path& path() const;
  std::vector<BagTopicInfo> topics() const;
  // Bag record time of its first and last message.
  std::int64_t beginNs() const;
  std::int64_t endNs() const;

  // Decodes every message of `topics` in record-time order (a topic the bag lacks: FileError
  // naming it). A message that does not decode against its definition throws FileError naming
  // the bag, the topic, the message index and time, and the field.
  void read(const std::vector<std::string>& topics,
            const std::function<void(const RosMessage&)>& visit,
            const BagProgress& progress = {}) const;

 private:
  struct Impl;
  Impl* impl_;
};

// Formats a record time for messages and listings: seconds with 9 decimals ("1712345678.123456789").
std::string formatRosTime(std::int64_t ns);

}  // namespace actuate
