// A ROS 1 bag through io/RosBag: the checks before librosbag, librosbag's open and index, then
// every topic listed and every message decoded against the definition its connection stores.
#include "io/RosBag.h"
#include "tests/fuzz/FuzzSupport.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace actuate;
  const auto file = fuzz::writeInput("input.bag", data, size);
  fuzz::expectRefusalOrSuccess([&] {
    RosBag bag(file);
    std::vector<std::string> topics;
    for (const BagTopicInfo& t : bag.topics()) topics.push_back(t.topic);
    std::size_t fields = 0;
    bag.read(topics, [&](const RosMessage& m) { fields += m.value.items.size(); },
             [](std::uint64_t, std::uint64_t) { return true; });
    (void)fields;
  });
  return 0;
}
