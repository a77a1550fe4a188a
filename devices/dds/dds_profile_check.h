#pragma once
// A --dds-profile file checked before Fast DDS reads it: Fast DDS logs its own multi-line
// XML errors on stderr, so a bad file is refused here first with one line naming the file,
// what is wrong and what is needed.
#include <string>

namespace fes::devices {

// The participant profile every FES Cycle DDS program creates its participant from.
inline constexpr const char* kDdsParticipantProfile = "fescycle_participant";

// "" when `path` is a readable, well-formed UTF-8 XML file whose root is <dds> (holding
// <profiles>) or <profiles>, with a <participant profile_name="fescycle_participant">;
// else "--dds-profile: '<path>' ..." saying what is wrong.
std::string checkDdsProfile(const std::string& path);

}  // namespace fes::devices
