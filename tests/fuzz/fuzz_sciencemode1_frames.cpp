// Fuzz target: the ScienceMode1 streaming frame parser and decoders
// (devices/rehastim/sciencemode1_codec.h FrameParser::feed, decodeInit / decodeUpdate /
// decodeStop / decodeSinglePulse), as the RehaStim1 driver and the fake stimulator read
// a serial line. Checked: the frames do not depend on how the bytes are chunked; every
// byte is in one frame or counted as skipped; a frame is at most 25 bytes, starts with
// bit 7 set and has it clear after; a decoded command re-encodes and decodes to itself;
// after any garbage the parser resynchronises on the next valid packet.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fuzz_check.h"
#include "rehastim/sciencemode1_codec.h"

namespace sm = fes::devices::sciencemode1;

namespace {

// the worked example of the protocol notes: channels 1, 2 and 5, t1 = 50 ms
const sm::Bytes kInit{0x94, 0x44, 0x62, 0x00, 0x70, 0x62};

std::string describe(const sm::ParsedFrame& f) {
  std::string s = std::string(sm::toString(f.kind)) + " [";
  for (const uint8_t b : f.bytes) s += std::to_string(b) + " ";
  return s + "] " + f.error;
}

bool sameFrames(const std::vector<sm::ParsedFrame>& a, const std::vector<sm::ParsedFrame>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].bytes != b[i].bytes || a[i].kind != b[i].kind || a[i].command != b[i].command ||
        a[i].error != b[i].error) {
      return false;
    }
  }
  return true;
}

void checkFrame(const sm::ParsedFrame& f) {
  using fes::fuzz::check;
  check(!f.bytes.empty() && f.bytes.size() <= 1 + 3 * sm::kChannels, "a frame is 1..25 bytes",
        [&] { return std::string(describe(f)); });
  check((f.bytes[0] & 0x80) != 0, "a frame starts with bit 7 set",
        [&] { return std::string(describe(f)); });
  for (std::size_t i = 1; i < f.bytes.size(); ++i) {
    check((f.bytes[i] & 0x80) == 0, "a frame's later bytes have bit 7 clear",
          [&] { return std::string(describe(f)); });
  }
  check(f.command.has_value() == f.error.empty(), "a frame has a command or an error",
        [&] { return std::string(describe(f)); });
  check(static_cast<int>(f.kind) == ((f.bytes[0] >> 5) & 0x3), "a frame's kind is its ident",
        [&] { return std::string(describe(f)); });
  if (!f.command) return;
  check(sm::kindOf(*f.command) == f.kind, "a decoded command has the frame's kind",
        [&] { return std::string(describe(f)); });
  // the update's don't-care bits are not kept, so compare decoded fields, not bytes
  const auto encoded = sm::encode(*f.command);
  check(encoded.ok(), "a decoded command encodes",
        [&] { return std::string(encoded.ok() ? describe(f) : encoded.error()); });
  std::optional<sm::Command> back;
  switch (f.kind) {
    case sm::CommandKind::init:
      if (auto r = sm::decodeInit(encoded.value())) back = r.value();
      break;
    case sm::CommandKind::update:
      if (auto r = sm::decodeUpdate(encoded.value())) back = r.value();
      break;
    case sm::CommandKind::stop:
      if (auto r = sm::decodeStop(encoded.value())) back = r.value();
      break;
    case sm::CommandKind::single_pulse:
      if (auto r = sm::decodeSinglePulse(encoded.value())) back = r.value();
      break;
  }
  check(back == f.command, "encode -> decode gives the decoded command back",
        [&] { return std::string(describe(f)); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using fes::fuzz::check;
  const std::span<const uint8_t> input(data, size);

  // the whole input at once
  sm::FrameParser whole;
  std::vector<sm::ParsedFrame> frames = whole.feed(input);

  // the same bytes in chunks of 1..8 bytes, sizes taken from the data itself
  sm::FrameParser chunked;
  std::vector<sm::ParsedFrame> chunked_frames;
  for (std::size_t at = 0; at < size;) {
    const std::size_t n = std::min<std::size_t>(1 + (data[at] & 0x7), size - at);
    chunked.feed(input.subspan(at, n), chunked_frames);
    at += n;
  }
  check(sameFrames(frames, chunked_frames), "frames do not depend on the chunking");
  check(whole.skippedBytes() == chunked.skippedBytes(), "skipped bytes do not depend on chunking");

  // resynchronisation: a valid init after anything is found as that init
  const std::size_t before = frames.size();
  whole.feed(kInit, frames);
  check(frames.size() > before, "a valid init after the input gives a frame");
  check(frames.back().bytes == kInit && frames.back().command.has_value() &&
            std::holds_alternative<sm::InitFields>(*frames.back().command),
        "the parser resynchronises on a valid init",
        [&] { return std::string(describe(frames.back())); });
  check(whole.updateChannelCount() == 3, "a valid init sets the update channel count");

  std::size_t accounted = whole.skippedBytes();
  for (const sm::ParsedFrame& f : frames) {
    checkFrame(f);
    accounted += f.bytes.size();
  }
  check(accounted == size + kInit.size(), "every byte is in a frame or skipped", [&] {
    return std::string(std::to_string(accounted) + " of " + std::to_string(size + kInit.size()));
  });

  // the whole-packet decoders on the raw input
  if (auto r = sm::decodeInit(input))
    checkFrame({sm::Bytes(input.begin(), input.end()), sm::CommandKind::init, r.value(), ""});
  if (auto r = sm::decodeUpdate(input))
    checkFrame({sm::Bytes(input.begin(), input.end()), sm::CommandKind::update, r.value(), ""});
  if (auto r = sm::decodeStop(input))
    checkFrame({sm::Bytes(input.begin(), input.end()), sm::CommandKind::stop, r.value(), ""});
  if (auto r = sm::decodeSinglePulse(input)) {
    checkFrame(
        {sm::Bytes(input.begin(), input.end()), sm::CommandKind::single_pulse, r.value(), ""});
  }
  return 0;
}
