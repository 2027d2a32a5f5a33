#include "io/LibraryVersions.h"

#include <sndfile.h>

#include <Eigen/Core>
#include <assimp/version.h>
#include <nlohmann/json.hpp>

namespace actuate {

std::string pclVersion();  // io/PointCloudIO.cpp keeps the PCL headers to itself

std::map<std::string, std::string> libraryVersions() {
  std::map<std::string, std::string> v;
  v["eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
               "." + std::to_string(EIGEN_MINOR_VERSION);
  v["libsndfile"] = sf_version_string();
  v["assimp"] = std::to_string(aiGetVersionMajor()) + "." + std::to_string(aiGetVersionMinor()) +
                "." + std::to_string(aiGetVersionPatch());
  v["nlohmann_json"] = std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                       std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                       std::to_string(NLOHMANN_JSON_VERSION_PATCH);
  v["pcl"] = pclVersion();
  return v;
}

}  // namespace actuate
