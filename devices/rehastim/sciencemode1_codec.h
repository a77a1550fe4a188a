#pragma once
// Hasomed RehaStim1 ScienceMode (v1), Continuous Channel List mode: a pure encoder and
// decoder of the four commands (init, update, stop, single pulse) and the one-byte
// acknowledgement. No I/O. Byte layouts and worked examples:
// ../shared/reference/sciencemode1.md. Every encoder checks every field against the
// protocol's range and returns one message naming the field, its value and the range.
//
// Framing: a packet's first byte has bit 7 set, every following byte bit 7 clear. An
// update carries no channel numbers: its length (1 + 3 per channel) follows from the
// Channel_Stim mask of the init before it, so the streaming FrameParser remembers the
// channel count of the last valid init it saw.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "core/result.h"

namespace fes::devices::sciencemode1 {

using Bytes = std::vector<uint8_t>;

// Bits 6-5 of a packet's first byte, bits 7-6 of its acknowledgement.
enum class CommandKind : uint8_t { init = 0, update = 1, stop = 2, single_pulse = 3 };
const char* toString(CommandKind kind);  // "init", "update", "stop", "single pulse"

inline constexpr int kChannels = 8;  // 1-4 module A, 5-8 module B
inline constexpr int kMaxPulseWidth_us = 500;
inline constexpr int kMinPulseWidth_us = 10;  // 0 = no pulse
inline constexpr int kMaxCurrent_mA = 127;
inline constexpr int kMinMainTime = 4;     // t1 = 3 ms
inline constexpr int kMaxMainTime = 2045;  // t1 = 1023.5 ms
inline constexpr int kMinGroupTime = 3;    // t2 = 3 ms
inline constexpr int kMaxGroupTime = 29;   // t2 = 16 ms
inline constexpr uint8_t kStopByte = 0xC0;

struct InitFields {
  int n_factor = 0;          // 3 bit: low-frequency channels every (N_Factor + 1)-th period
  uint8_t channel_stim = 0;  // bit 0 = channel 1
  uint8_t channel_lf = 0;    // subset of channel_stim
  int group_time = 0;        // 5 bit, t2 = GT * 0.5 ms + 1.5 ms
  int main_time = 0;         // 11 bit, t1 = MT * 0.5 ms + 1 ms
  bool operator==(const InitFields&) const = default;
};

enum class PulseMode : int { single = 0, doublet = 1, triplet = 2 };

struct ChannelPulseFields {
  int mode = 0;            // PulseMode, 2 bit
  int pulse_width_us = 0;  // 0 or 10..500, 9 bit
  int current_mA = 0;      // 0..127, 7 bit
  bool operator==(const ChannelPulseFields&) const = default;
};

// One entry per channel of the init's Channel_Stim, in ascending channel order.
struct UpdateFields {
  std::vector<ChannelPulseFields> channels;
  bool operator==(const UpdateFields&) const = default;
};

struct StopFields {
  bool operator==(const StopFields&) const = default;
};

struct SinglePulseFields {
  int channel_number = 0;  // 0..7 = channel 1..8
  int pulse_width_us = 0;
  int current_mA = 0;
  bool operator==(const SinglePulseFields&) const = default;
};

using Command = std::variant<InitFields, UpdateFields, StopFields, SinglePulseFields>;
CommandKind kindOf(const Command& command);

// Times of the channel list, ms.
double mainPeriod_ms(int main_time);       // t1
double interPulseTime_ms(int group_time);  // t2
int channelsOnModuleA(uint8_t channel_mask);
int channelsOnModuleB(uint8_t channel_mask);
int channelCount(uint8_t channel_mask);

// The Main_Time whose period is the shortest one not shorter than 1/frequency, i.e. the
// frequency actually stimulated (1000 / t1) is never above the requested one; it is
// below it by at most one 0.5 ms step of t1 (40 Hz -> MT 48, exactly 40 Hz; 30 Hz -> MT
// 65, 29.85 Hz). Fails outside 0.977..333.3 Hz or for a non-finite frequency.
Result<int> mainTimeForFrequency(double frequency_Hz);
double frequencyOfMainTime(int main_time);  // 1000 / t1, Hz
// The shortest Group_Time whose t2 fits every selected channel's 1.5 ms slot on the more
// loaded module (t2 >= 1.5 ms x max(channels on A, channels on B)), at least 3 ms.
int minimumGroupTime(uint8_t channel_stim);

// Field and CCL-timing checks; "" = valid, else one line naming the field, value, range.
std::string validateInit(const InitFields& init);
std::string validateChannelPulse(const ChannelPulseFields& pulse, int index);
std::string validateUpdate(const UpdateFields& update);
std::string validateSinglePulse(const SinglePulseFields& pulse);
// The update against the init it follows: one entry per selected channel, and the
// pulse-group rule t1 >= n_pg x t2 + 1.5 ms (n_pg = 1, 2, 3 for the largest mode used).
std::string validateUpdateForInit(const UpdateFields& update, const InitFields& init);

Result<Bytes> encodeInit(const InitFields& init);
Result<Bytes> encodeUpdate(const UpdateFields& update);
Result<Bytes> encodeUpdate(const UpdateFields& update, const InitFields& init);
Bytes encodeStop();
Result<Bytes> encodeSinglePulse(const SinglePulseFields& pulse);
Result<Bytes> encode(const Command& command);

// One whole packet back to its fields: header, length, checksum and field ranges are all
// checked; the error names what is wrong. The update's channel count is its length's.
Result<InitFields> decodeInit(std::span<const uint8_t> bytes);
Result<UpdateFields> decodeUpdate(std::span<const uint8_t> bytes);
Result<StopFields> decodeStop(std::span<const uint8_t> bytes);
Result<SinglePulseFields> decodeSinglePulse(std::span<const uint8_t> bytes);

// The stimulator's one-byte answer: bits 7-6 the ident, bit 0 set = OK.
struct Acknowledgement {
  CommandKind kind = CommandKind::init;
  bool ok = false;
  bool operator==(const Acknowledgement&) const = default;
};
Acknowledgement decodeAcknowledgement(uint8_t byte);
uint8_t encodeAcknowledgement(CommandKind kind, bool ok);

// One framed packet the parser found: its bytes, the ident of its first byte, and either
// the decoded command or why it is not one (checksum, truncated, field out of range,
// update with no init before it).
struct ParsedFrame {
  Bytes bytes;
  CommandKind kind = CommandKind::init;
  std::optional<Command> command;
  std::string error;  // "" when command is set
};

// Streaming parser: bytes in any chunking in, frames out. Bytes with bit 7 clear outside
// a packet are skipped (counted); a first byte arriving inside a packet ends it as
// truncated and starts the next one, so the parser resynchronises at the first packet
// after any garbage. Never reads outside its input; memory bounded (25 bytes).
class FrameParser {
 public:
  // Appends the frames completed by these bytes to `out`.
  void feed(std::span<const uint8_t> bytes, std::vector<ParsedFrame>& out);
  std::vector<ParsedFrame> feed(std::span<const uint8_t> bytes);
  // The channel count of updates until the next valid init (0 = unknown: an update is
  // then reported as an error at once and its bytes skipped).
  void setUpdateChannelCount(int channels);
  int updateChannelCount() const { return update_channels_; }
  size_t skippedBytes() const { return skipped_; }

 private:
  void finish(std::vector<ParsedFrame>& out);
  Bytes pending_;
  size_t expected_ = 0;  // length of the packet in pending_, 0 = none open
  int update_channels_ = 0;
  size_t skipped_ = 0;
};

}  // namespace fes::devices::sciencemode1
