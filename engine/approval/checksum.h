#pragma once
// The checksum an approval keeps of the approved pattern: FNV-1a, 64 bit (offset basis
// 0xcbf29ce484222325, prime 0x100000001b3), over the bytes of the pattern's stored
// pattern_json, written as 16 lower-case hex digits. It detects a changed pattern row (an
// accident, a bad copy); it is not a cryptographic signature.
#include <cstdint>
#include <string>
#include <string_view>

namespace fes::approval {

std::uint64_t fnv1a64(std::string_view bytes);
std::string checksumHex(std::string_view bytes);  // fnv1a64 as 16 lower-case hex digits

}  // namespace fes::approval
