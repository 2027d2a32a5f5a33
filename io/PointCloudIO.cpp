// PCL's template-heavy headers are confined to this file.
#include <pcl/pcl_config.h>

#include <string>

namespace actuate {
std::string pclVersion() { return PCL_VERSION_PRETTY; }
}  // namespace actuate
