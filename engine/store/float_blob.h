#pragma once
// Internal to engine/store: float vectors as BLOBs of little-endian IEEE-754 float32,
// 4 bytes per entry, so stored values read back bit-exact on any host.
#include <bit>
#include <cstdint>

namespace fes::store::detail {

inline void encodeFloats(const float* values, int count, unsigned char* out) {
  for (int i = 0; i < count; ++i) {
    const auto bits = std::bit_cast<std::uint32_t>(values[i]);
    for (int b = 0; b < 4; ++b) out[4 * i + b] = static_cast<unsigned char>(bits >> (8 * b));
  }
}

inline void decodeFloats(const unsigned char* in, int count, float* values) {
  for (int i = 0; i < count; ++i) {
    std::uint32_t bits = 0;
    for (int b = 0; b < 4; ++b) bits |= static_cast<std::uint32_t>(in[4 * i + b]) << (8 * b);
    values[i] = std::bit_cast<float>(bits);
  }
}

}  // namespace fes::store::detail
