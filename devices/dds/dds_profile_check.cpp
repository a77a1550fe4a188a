#include "dds/dds_profile_check.h"

#include <tinyxml2.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/file_io.h"

namespace fes::devices {
namespace {

const std::string kNeeded = std::string("a Fast DDS XML profile file with <dds><profiles>") +
                            "<participant profile_name=\"" + kDdsParticipantProfile +
                            "\"> is needed";

bool hasParticipantProfile(const tinyxml2::XMLElement& profiles) {
  for (const tinyxml2::XMLElement* p = profiles.FirstChildElement("participant"); p != nullptr;
       p = p->NextSiblingElement("participant")) {
    const char* name = p->Attribute("profile_name");
    if (name != nullptr && std::strcmp(name, kDdsParticipantProfile) == 0) return true;
  }
  return false;
}

}  // namespace

std::string checkDdsProfile(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string file = "--dds-profile: '" + path + "' ";
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) return file + "does not exist; " + kNeeded;
  if (fs::is_directory(status)) return file + "is a directory, not a file; " + kNeeded;
  std::ifstream in(path, std::ios::binary);
  if (!in) return file + "cannot be read (" + std::strerror(errno) + "); " + kNeeded;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (in.bad()) return file + "cannot be read (read error); " + kNeeded;
  if (text.empty()) return file + "is empty; " + kNeeded;
  if (const std::size_t line = firstNonUtf8Line(text); line != 0) {
    return file + "line " + std::to_string(line) + " is not UTF-8 text; " + kNeeded;
  }
  tinyxml2::XMLDocument document;
  if (document.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    return file + "is not well-formed XML (line " + std::to_string(document.ErrorLineNum()) + ": " +
           tinyxml2::XMLDocument::ErrorIDToName(document.ErrorID()) + "); " + kNeeded;
  }
  const tinyxml2::XMLElement* root = document.RootElement();
  const tinyxml2::XMLElement* profiles = nullptr;
  if (root != nullptr && std::strcmp(root->Name(), "profiles") == 0) {
    profiles = root;
  } else if (root != nullptr && std::strcmp(root->Name(), "dds") == 0) {
    profiles = root->FirstChildElement("profiles");
    if (profiles == nullptr) return file + "has no <profiles> element in <dds>; " + kNeeded;
  } else {
    return file + "has root element <" + (root != nullptr ? root->Name() : "") +
           ">, not <dds> or <profiles>; " + kNeeded;
  }
  if (!hasParticipantProfile(*profiles)) {
    return file + "has no <participant profile_name=\"" + kDdsParticipantProfile +
           "\"> in <profiles>; " + kNeeded;
  }
  return {};
}

}  // namespace fes::devices
