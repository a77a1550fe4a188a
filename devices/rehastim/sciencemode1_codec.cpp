#include "rehastim/sciencemode1_codec.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>

namespace fes::devices::sciencemode1 {

namespace {

uint8_t byteOf(int value) { return static_cast<uint8_t>(value & 0xFF); }

std::string hex2(int value) {
  static const char* digits = "0123456789ABCDEF";
  std::string text = "0x";
  text += digits[(value >> 4) & 0xF];
  text += digits[value & 0xF];
  return text;
}

std::string outside(const std::string& field, int value, const std::string& range) {
  return field + " = " + std::to_string(value) + " is outside " + range;
}

std::string rangeError(const std::string& field, int value, int lo, int hi,
                       const std::string& unit = "") {
  if (value >= lo && value <= hi) return {};
  std::string range = "[";
  range.append(std::to_string(lo)).append(", ").append(std::to_string(hi)).append("]");
  if (!unit.empty()) range.append(" ").append(unit);
  return outside(field, value, range);
}

std::string widthError(const std::string& field, int width_us) {
  if (width_us == 0 || (width_us >= kMinPulseWidth_us && width_us <= kMaxPulseWidth_us)) return {};
  return outside(field, width_us, "0 or [10, 500] us");
}

// The 3 bytes of one pulse shared by update and single pulse: `high` holds bits 6-2 of
// the first (Mode in 6-5, or Channel_Number in 6-4), PW[8:7] goes into bits 1-0.
void appendPulse(Bytes& out, int high, int width_us, int current_mA) {
  out.push_back(byteOf((high & 0x7C) | ((width_us >> 7) & 0x3)));
  out.push_back(byteOf(width_us & 0x7F));
  out.push_back(byteOf(current_mA & 0x7F));
}

bool continuationBytesOk(std::span<const uint8_t> bytes) {
  return std::all_of(bytes.begin() + 1, bytes.end(), [](uint8_t b) { return (b & 0x80) == 0; });
}

std::string headerError(std::span<const uint8_t> bytes, CommandKind kind, size_t length) {
  const std::string name = toString(kind);
  if (bytes.size() != length) {
    return name + ": " + std::to_string(bytes.size()) + " bytes, expected " +
           std::to_string(length);
  }
  if ((bytes[0] & 0x80) == 0 || static_cast<CommandKind>((bytes[0] >> 5) & 0x3) != kind) {
    return name + ": first byte " + hex2(bytes[0]) + " is not a " + name + " header";
  }
  if (!continuationBytesOk(bytes)) return name + ": a byte after the first has bit 7 set";
  return {};
}

}  // namespace

const char* toString(CommandKind kind) {
  switch (kind) {
    case CommandKind::init:
      return "init";
    case CommandKind::update:
      return "update";
    case CommandKind::stop:
      return "stop";
    case CommandKind::single_pulse:
      return "single pulse";
  }
  return "?";
}

CommandKind kindOf(const Command& command) { return static_cast<CommandKind>(command.index()); }

double mainPeriod_ms(int main_time) { return main_time * 0.5 + 1.0; }
double interPulseTime_ms(int group_time) { return group_time * 0.5 + 1.5; }
int channelsOnModuleA(uint8_t channel_mask) { return std::popcount<uint8_t>(channel_mask & 0x0F); }
int channelsOnModuleB(uint8_t channel_mask) { return std::popcount<uint8_t>(channel_mask & 0xF0); }
int channelCount(uint8_t channel_mask) { return std::popcount(channel_mask); }

Result<int> mainTimeForFrequency(double frequency_Hz) {
  const double lo = 1000.0 / mainPeriod_ms(kMaxMainTime);
  const double hi = 1000.0 / mainPeriod_ms(kMinMainTime);
  if (!std::isfinite(frequency_Hz) || frequency_Hz < lo || frequency_Hz > hi) {
    return Error{"frequency = " + std::to_string(frequency_Hz) + " Hz is outside [" +
                 std::to_string(lo) + ", " + std::to_string(hi) + "] Hz (Main_Time " +
                 std::to_string(kMinMainTime) + ".." + std::to_string(kMaxMainTime) + ")"};
  }
  // t1 = 1000 / f ms = MT * 0.5 + 1  ->  MT = 2000 / f - 2, rounded up (longer period, never
  // a higher frequency); the 1e-9 keeps an exact step (40 Hz -> 48) from rounding up once more.
  const double exact = 2000.0 / frequency_Hz - 2.0;
  const int main_time = static_cast<int>(std::ceil(exact - 1e-9));
  return std::clamp(main_time, kMinMainTime, kMaxMainTime);
}

double frequencyOfMainTime(int main_time) { return 1000.0 / mainPeriod_ms(main_time); }

int minimumGroupTime(uint8_t channel_stim) {
  const int busiest = std::max(channelsOnModuleA(channel_stim), channelsOnModuleB(channel_stim));
  // t2 = GT * 0.5 + 1.5 >= 1.5 * busiest  ->  GT >= 3 * busiest - 3
  return std::clamp(3 * busiest - 3, kMinGroupTime, kMaxGroupTime);
}

std::string validateInit(const InitFields& init) {
  if (auto m = rangeError("init: N_Factor", init.n_factor, 0, 7); !m.empty()) return m;
  if (init.channel_stim == 0) return "init: Channel_Stim = 0x00 selects no channel, need >= 1";
  if ((init.channel_lf & ~init.channel_stim) != 0) {
    return "init: Channel_Lf = " + hex2(init.channel_lf) +
           " flags channels not in Channel_Stim = " + hex2(init.channel_stim);
  }
  if (auto m = rangeError("init: Group_Time", init.group_time, kMinGroupTime, kMaxGroupTime,
                          "(t2 3..16 ms)");
      !m.empty()) {
    return m;
  }
  if (auto m = rangeError("init: Main_Time", init.main_time, kMinMainTime, kMaxMainTime,
                          "(t1 3..1023.5 ms)");
      !m.empty()) {
    return m;
  }
  const double t1 = mainPeriod_ms(init.main_time);
  const double t2 = interPulseTime_ms(init.group_time);
  const int busiest =
      std::max(channelsOnModuleA(init.channel_stim), channelsOnModuleB(init.channel_stim));
  if (t2 < 1.5 * busiest) {
    return "init: Group_Time = " + std::to_string(init.group_time) +
           " gives t2 = " + std::to_string(t2) + " ms, below 1.5 ms x " + std::to_string(busiest) +
           " channels on one module (need Group_Time >= " +
           std::to_string(minimumGroupTime(init.channel_stim)) + ")";
  }
  if (t1 < t2 + 1.5) {
    return "init: Main_Time = " + std::to_string(init.main_time) +
           " gives t1 = " + std::to_string(t1) +
           " ms, below t2 + 1.5 ms = " + std::to_string(t2 + 1.5) + " ms";
  }
  return {};
}

std::string validateChannelPulse(const ChannelPulseFields& pulse, int index) {
  const std::string name = "update: channel entry " + std::to_string(index + 1) + " ";
  if (auto m = rangeError(name + "Mode", pulse.mode, 0, 2, "(0 single, 1 doublet, 2 triplet)");
      !m.empty()) {
    return m;
  }
  if (auto m = widthError(name + "Pulse_Width", pulse.pulse_width_us); !m.empty()) return m;
  return rangeError(name + "Pulse_Current", pulse.current_mA, 0, kMaxCurrent_mA, "mA");
}

std::string validateUpdate(const UpdateFields& update) {
  if (update.channels.empty() || update.channels.size() > kChannels) {
    return outside("update: channel entries", static_cast<int>(update.channels.size()), "[1, 8]");
  }
  for (size_t i = 0; i < update.channels.size(); ++i) {
    if (auto m = validateChannelPulse(update.channels[i], static_cast<int>(i)); !m.empty()) {
      return m;
    }
  }
  return {};
}

std::string validateUpdateForInit(const UpdateFields& update, const InitFields& init) {
  if (auto m = validateUpdate(update); !m.empty()) return m;
  const int selected = channelCount(init.channel_stim);
  if (static_cast<int>(update.channels.size()) != selected) {
    return "update: " + std::to_string(update.channels.size()) + " channel entries, the init's " +
           "Channel_Stim = " + hex2(init.channel_stim) + " selects " + std::to_string(selected);
  }
  int largest_mode = 0;
  for (const auto& c : update.channels) largest_mode = std::max(largest_mode, c.mode);
  const int n_pg = largest_mode + 1;
  const double t1 = mainPeriod_ms(init.main_time);
  const double t2 = interPulseTime_ms(init.group_time);
  if (t1 < n_pg * t2 + 1.5) {
    return "update: Mode " + std::to_string(largest_mode) + " needs t1 >= " + std::to_string(n_pg) +
           " x t2 + 1.5 ms = " + std::to_string(n_pg * t2 + 1.5) +
           " ms, the init's t1 = " + std::to_string(t1) + " ms";
  }
  return {};
}

std::string validateSinglePulse(const SinglePulseFields& pulse) {
  if (auto m =
          rangeError("single pulse: Channel_Number", pulse.channel_number, 0, 7, "(channel 1..8)");
      !m.empty()) {
    return m;
  }
  if (auto m = widthError("single pulse: Pulse_Width", pulse.pulse_width_us); !m.empty()) {
    return m;
  }
  return rangeError("single pulse: Pulse_Current", pulse.current_mA, 0, kMaxCurrent_mA, "mA");
}

Result<Bytes> encodeInit(const InitFields& init) {
  if (auto m = validateInit(init); !m.empty()) return Error{m};
  const int check =
      (init.n_factor + init.channel_stim + init.channel_lf + init.group_time + init.main_time) % 8;
  const int nf = init.n_factor;
  const int stim = init.channel_stim;
  const int lf = init.channel_lf;
  const int gt = init.group_time;
  const int mt = init.main_time;
  return Bytes{byteOf(0x80 | (check << 2) | ((nf >> 1) & 0x3)),
               byteOf(((nf & 0x1) << 6) | ((stim >> 2) & 0x3F)),
               byteOf(((stim & 0x3) << 5) | ((lf >> 3) & 0x1F)),
               byteOf(((lf & 0x7) << 4) | ((gt >> 3) & 0x3)),
               byteOf(((gt & 0x7) << 4) | ((mt >> 7) & 0xF)),
               byteOf(mt & 0x7F)};
}

Result<Bytes> encodeUpdate(const UpdateFields& update) {
  if (auto m = validateUpdate(update); !m.empty()) return Error{m};
  int sum = 0;
  for (const auto& c : update.channels) sum += c.mode + c.pulse_width_us + c.current_mA;
  Bytes out{byteOf(0xA0 | (sum % 32))};
  for (const auto& c : update.channels)
    appendPulse(out, (c.mode & 0x3) << 5, c.pulse_width_us, c.current_mA);
  return out;
}

Result<Bytes> encodeUpdate(const UpdateFields& update, const InitFields& init) {
  if (auto m = validateUpdateForInit(update, init); !m.empty()) return Error{m};
  return encodeUpdate(update);
}

Bytes encodeStop() { return Bytes{kStopByte}; }

Result<Bytes> encodeSinglePulse(const SinglePulseFields& pulse) {
  if (auto m = validateSinglePulse(pulse); !m.empty()) return Error{m};
  const int check = (pulse.channel_number + pulse.pulse_width_us + pulse.current_mA) % 32;
  Bytes out{byteOf(0xE0 | check)};
  appendPulse(out, (pulse.channel_number & 0x7) << 4, pulse.pulse_width_us, pulse.current_mA);
  return out;
}

Result<Bytes> encode(const Command& command) {
  if (const auto* init = std::get_if<InitFields>(&command)) return encodeInit(*init);
  if (const auto* update = std::get_if<UpdateFields>(&command)) return encodeUpdate(*update);
  if (const auto* pulse = std::get_if<SinglePulseFields>(&command)) {
    return encodeSinglePulse(*pulse);
  }
  return encodeStop();
}

Result<InitFields> decodeInit(std::span<const uint8_t> b) {
  if (auto m = headerError(b, CommandKind::init, 6); !m.empty()) return Error{m};
  InitFields init;
  init.n_factor = ((b[0] & 0x3) << 1) | ((b[1] >> 6) & 0x1);
  init.channel_stim = byteOf(((b[1] & 0x3F) << 2) | ((b[2] >> 5) & 0x3));
  init.channel_lf = byteOf(((b[2] & 0x1F) << 3) | ((b[3] >> 4) & 0x7));
  init.group_time = ((b[3] & 0x3) << 3) | ((b[4] >> 4) & 0x7);
  init.main_time = ((b[4] & 0xF) << 7) | (b[5] & 0x7F);
  const int check =
      (init.n_factor + init.channel_stim + init.channel_lf + init.group_time + init.main_time) % 8;
  const int sent = (b[0] >> 2) & 0x7;
  if (check != sent) {
    return Error{"init: checksum " + std::to_string(sent) + " in the packet, fields give " +
                 std::to_string(check)};
  }
  if (auto m = validateInit(init); !m.empty()) return Error{m};
  return init;
}

Result<UpdateFields> decodeUpdate(std::span<const uint8_t> b) {
  if (b.size() < 4 || (b.size() - 1) % 3 != 0 || b.size() > 1 + 3 * kChannels) {
    return Error{"update: " + std::to_string(b.size()) + " bytes, expected 1 + 3 x (1..8)"};
  }
  if (auto m = headerError(b, CommandKind::update, b.size()); !m.empty()) return Error{m};
  UpdateFields update;
  int sum = 0;
  for (size_t i = 1; i + 2 < b.size(); i += 3) {
    ChannelPulseFields c;
    c.mode = (b[i] >> 5) & 0x3;  // bits 4-2 are don't-care
    c.pulse_width_us = ((b[i] & 0x3) << 7) | (b[i + 1] & 0x7F);
    c.current_mA = b[i + 2] & 0x7F;
    sum += c.mode + c.pulse_width_us + c.current_mA;
    update.channels.push_back(c);
  }
  const int sent = b[0] & 0x1F;
  if (sum % 32 != sent) {
    return Error{"update: checksum " + std::to_string(sent) + " in the packet, fields give " +
                 std::to_string(sum % 32)};
  }
  if (auto m = validateUpdate(update); !m.empty()) return Error{m};
  return update;
}

Result<StopFields> decodeStop(std::span<const uint8_t> b) {
  if (auto m = headerError(b, CommandKind::stop, 1); !m.empty()) return Error{m};
  if (b[0] != kStopByte) return Error{"stop: byte " + hex2(b[0]) + ", expected 0xC0"};
  return StopFields{};
}

Result<SinglePulseFields> decodeSinglePulse(std::span<const uint8_t> b) {
  if (auto m = headerError(b, CommandKind::single_pulse, 4); !m.empty()) return Error{m};
  SinglePulseFields pulse;
  pulse.channel_number = (b[1] >> 4) & 0x7;
  pulse.pulse_width_us = ((b[1] & 0x3) << 7) | (b[2] & 0x7F);
  pulse.current_mA = b[3] & 0x7F;
  const int check = (pulse.channel_number + pulse.pulse_width_us + pulse.current_mA) % 32;
  const int sent = b[0] & 0x1F;
  if (check != sent) {
    return Error{"single pulse: checksum " + std::to_string(sent) + " in the packet, fields give " +
                 std::to_string(check)};
  }
  if (auto m = validateSinglePulse(pulse); !m.empty()) return Error{m};
  return pulse;
}

Acknowledgement decodeAcknowledgement(uint8_t byte) {
  return {static_cast<CommandKind>((byte >> 6) & 0x3), (byte & 0x1) != 0};
}

uint8_t encodeAcknowledgement(CommandKind kind, bool ok) {
  return byteOf((static_cast<int>(kind) << 6) | (ok ? 1 : 0));
}

// --- streaming parser ---

void FrameParser::setUpdateChannelCount(int channels) {
  update_channels_ = std::clamp(channels, 0, kChannels);
}

std::vector<ParsedFrame> FrameParser::feed(std::span<const uint8_t> bytes) {
  std::vector<ParsedFrame> out;
  feed(bytes, out);
  return out;
}

void FrameParser::feed(std::span<const uint8_t> bytes, std::vector<ParsedFrame>& out) {
  for (const uint8_t byte : bytes) {
    if ((byte & 0x80) != 0) {
      if (expected_ != 0) {  // a new first byte inside a packet: the open one is cut short
        ParsedFrame cut;
        cut.kind = static_cast<CommandKind>((pending_[0] >> 5) & 0x3);
        cut.bytes = pending_;
        cut.error = std::string(toString(cut.kind)) + ": truncated, " +
                    std::to_string(pending_.size()) + " of " + std::to_string(expected_) +
                    " bytes before the next packet";
        out.push_back(std::move(cut));
        pending_.clear();
        expected_ = 0;
      }
      const auto kind = static_cast<CommandKind>((byte >> 5) & 0x3);
      switch (kind) {
        case CommandKind::init:
          expected_ = 6;
          break;
        case CommandKind::update:
          expected_ = update_channels_ == 0 ? 0 : 1 + 3 * static_cast<size_t>(update_channels_);
          break;
        case CommandKind::stop:
          expected_ = 1;
          break;
        case CommandKind::single_pulse:
          expected_ = 4;
          break;
      }
      if (expected_ == 0) {  // update with unknown length: reported now, its body skipped
        ParsedFrame frame;
        frame.kind = kind;
        frame.bytes = {byte};
        frame.error = "update: no valid init before it, its channel count is unknown";
        out.push_back(std::move(frame));
        continue;
      }
      pending_.assign(1, byte);
    } else if (expected_ == 0) {
      ++skipped_;  // garbage between packets
      continue;
    } else {
      pending_.push_back(byte);
    }
    if (pending_.size() == expected_) finish(out);
  }
}

void FrameParser::finish(std::vector<ParsedFrame>& out) {
  ParsedFrame frame;
  frame.bytes = pending_;
  frame.kind = static_cast<CommandKind>((pending_[0] >> 5) & 0x3);
  pending_.clear();
  expected_ = 0;
  auto take = [&frame](auto result) {
    if (result) {
      frame.command = Command{result.value()};
    } else {
      frame.error = result.error();
    }
  };
  switch (frame.kind) {
    case CommandKind::init: {
      auto init = decodeInit(frame.bytes);
      if (init) update_channels_ = channelCount(init.value().channel_stim);
      take(std::move(init));
      break;
    }
    case CommandKind::update:
      take(decodeUpdate(frame.bytes));
      break;
    case CommandKind::stop:
      take(decodeStop(frame.bytes));
      break;
    case CommandKind::single_pulse:
      take(decodeSinglePulse(frame.bytes));
      break;
  }
  out.push_back(std::move(frame));
}

}  // namespace fes::devices::sciencemode1
