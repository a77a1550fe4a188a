// The ScienceMode1 codec against the reference (../shared/reference/sciencemode1.md):
// every worked example byte for byte both ways, every field's range error by message,
// checksum errors, the Main_Time / Group_Time helpers, and the streaming parser over
// random chunkings and random garbage (fixed seeds).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "rehastim/sciencemode1_codec.h"

namespace {

namespace sm = fes::devices::sciencemode1;
using sm::Bytes;

const sm::InitFields kInit1{1, 0x13, 0x10, 7, 98};
const Bytes kInit1Bytes{0x94, 0x44, 0x62, 0x00, 0x70, 0x62};
const sm::InitFields kInit2{2, 0xA6, 0x06, 9, 31};
const Bytes kInit2Bytes{0x99, 0x29, 0x40, 0x61, 0x10, 0x1F};
const sm::UpdateFields kUpdate{{{0, 100, 52}, {2, 200, 55}, {1, 300, 72}, {1, 400, 92}}};
const Bytes kUpdateBytes{0xBB, 0x00, 0x64, 0x34, 0x41, 0x48, 0x37,
                         0x22, 0x2C, 0x48, 0x23, 0x10, 0x5C};
const sm::SinglePulseFields kPulse1{2, 200, 120};
const Bytes kPulse1Bytes{0xE2, 0x21, 0x48, 0x78};
const sm::SinglePulseFields kPulse2{5, 221, 55};
const Bytes kPulse2Bytes{0xF9, 0x51, 0x5D, 0x37};

TEST(ScienceMode1, WorkedExampleInitsEncodeAndDecode) {
  EXPECT_EQ(sm::encodeInit(kInit1).value(), kInit1Bytes);
  EXPECT_EQ(sm::encodeInit(kInit2).value(), kInit2Bytes);
  auto d1 = sm::decodeInit(kInit1Bytes);
  ASSERT_TRUE(d1) << d1.error();
  EXPECT_EQ(d1.value(), kInit1);
  auto d2 = sm::decodeInit(kInit2Bytes);
  ASSERT_TRUE(d2) << d2.error();
  EXPECT_EQ(d2.value(), kInit2);
}

TEST(ScienceMode1, WorkedExampleUpdateEncodesAndDecodes) {
  EXPECT_EQ(sm::encodeUpdate(kUpdate).value(), kUpdateBytes);
  auto decoded = sm::decodeUpdate(kUpdateBytes);
  ASSERT_TRUE(decoded) << decoded.error();
  EXPECT_EQ(decoded.value(), kUpdate);
  // the parser after the init it belongs to (channels 2, 3, 6, 8: four entries)
  sm::FrameParser parser;
  Bytes stream = kInit2Bytes;
  stream.insert(stream.end(), kUpdateBytes.begin(), kUpdateBytes.end());
  const auto frames = parser.feed(stream);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].bytes, kUpdateBytes);
  ASSERT_TRUE(frames[1].command) << frames[1].error;
  EXPECT_EQ(std::get<sm::UpdateFields>(*frames[1].command), kUpdate);
}

// The reference pairs this update with the second init, but a triplet needs
// t1 >= 3 x t2 + 1.5 ms = 19.5 ms and that init's t1 is 16.5 ms: the bytes are right,
// the pairing breaks the pulse-group rule, and the context check says so.
TEST(ScienceMode1, WorkedExampleUpdateBreaksTheTripletRuleOfItsInit) {
  const std::string m = sm::validateUpdateForInit(kUpdate, kInit2);
  EXPECT_EQ(m,
            "update: Mode 2 needs t1 >= 3 x t2 + 1.5 ms = 19.500000 ms, the init's t1 = "
            "16.500000 ms");
  EXPECT_FALSE(sm::encodeUpdate(kUpdate, kInit2));
  sm::UpdateFields doublets = kUpdate;
  doublets.channels[1].mode = 1;  // 2 x 6 + 1.5 = 13.5 ms <= 16.5 ms
  EXPECT_EQ(sm::validateUpdateForInit(doublets, kInit2), "");
  EXPECT_TRUE(sm::encodeUpdate(doublets, kInit2));
}

TEST(ScienceMode1, WorkedExampleSinglePulsesAndStop) {
  EXPECT_EQ(sm::encodeSinglePulse(kPulse1).value(), kPulse1Bytes);
  EXPECT_EQ(sm::encodeSinglePulse(kPulse2).value(), kPulse2Bytes);
  EXPECT_EQ(sm::decodeSinglePulse(kPulse1Bytes).value(), kPulse1);
  EXPECT_EQ(sm::decodeSinglePulse(kPulse2Bytes).value(), kPulse2);
  EXPECT_EQ(sm::encodeStop(), Bytes{0xC0});
  EXPECT_TRUE(sm::decodeStop(Bytes{0xC0}));
  EXPECT_EQ(sm::decodeStop(Bytes{0xC3}).error(), "stop: byte 0xC3, expected 0xC0");
  EXPECT_EQ(sm::encode(sm::Command{kPulse2}).value(), kPulse2Bytes);
  EXPECT_EQ(sm::encode(sm::Command{sm::StopFields{}}).value(), Bytes{0xC0});
}

TEST(ScienceMode1, AcknowledgementIdentAndStatus) {
  using K = sm::CommandKind;
  EXPECT_EQ(sm::encodeAcknowledgement(K::init, true), 0x01);
  EXPECT_EQ(sm::encodeAcknowledgement(K::update, true), 0x41);
  EXPECT_EQ(sm::encodeAcknowledgement(K::update, false), 0x40);
  EXPECT_EQ(sm::encodeAcknowledgement(K::stop, true), 0x81);
  EXPECT_EQ(sm::encodeAcknowledgement(K::single_pulse, false), 0xC0);
  for (int byte = 0; byte < 256; ++byte) {
    const auto ack = sm::decodeAcknowledgement(static_cast<uint8_t>(byte));
    EXPECT_EQ(static_cast<int>(ack.kind), byte >> 6);
    EXPECT_EQ(ack.ok, (byte & 1) == 1);
  }
}

struct RangeCase {
  sm::Command command;
  std::string message;
};

TEST(ScienceMode1, EveryFieldOutsideItsRangeIsRejectedByName) {
  auto init = [](int nf, int stim, int lf, int gt, int mt) {
    return sm::Command{
        sm::InitFields{nf, static_cast<uint8_t>(stim), static_cast<uint8_t>(lf), gt, mt}};
  };
  auto update = [](int mode, int pw, int current) {
    return sm::Command{sm::UpdateFields{{{0, 100, 10}, {mode, pw, current}}}};
  };
  auto pulse = [](int ch, int pw, int current) {
    return sm::Command{sm::SinglePulseFields{ch, pw, current}};
  };
  const std::vector<RangeCase> cases{
      {init(8, 0x13, 0, 7, 98), "init: N_Factor = 8 is outside [0, 7]"},
      {init(-1, 0x13, 0, 7, 98), "init: N_Factor = -1 is outside [0, 7]"},
      {init(0, 0x00, 0, 7, 98), "init: Channel_Stim = 0x00 selects no channel, need >= 1"},
      {init(0, 0x13, 0x20, 7, 98),
       "init: Channel_Lf = 0x20 flags channels not in Channel_Stim = 0x13"},
      {init(0, 0x13, 0, 2, 98), "init: Group_Time = 2 is outside [3, 29] (t2 3..16 ms)"},
      {init(0, 0x13, 0, 30, 98), "init: Group_Time = 30 is outside [3, 29] (t2 3..16 ms)"},
      {init(0, 0x13, 0, 7, 3), "init: Main_Time = 3 is outside [4, 2045] (t1 3..1023.5 ms)"},
      {init(0, 0x13, 0, 7, 2046), "init: Main_Time = 2046 is outside [4, 2045] (t1 3..1023.5 ms)"},
      // four channels on module A need t2 >= 6 ms (Group_Time 9)
      {init(0, 0x0F, 0, 8, 98),
       "init: Group_Time = 8 gives t2 = 5.500000 ms, below 1.5 ms x 4 channels on one module "
       "(need Group_Time >= 9)"},
      {init(0, 0x01, 0, 7, 8),
       "init: Main_Time = 8 gives t1 = 5.000000 ms, below t2 + 1.5 ms = 6.500000 ms"},
      {update(3, 100, 10),
       "update: channel entry 2 Mode = 3 is outside [0, 2] (0 single, 1 doublet, 2 triplet)"},
      {update(0, 9, 10), "update: channel entry 2 Pulse_Width = 9 is outside 0 or [10, 500] us"},
      {update(0, 501, 10),
       "update: channel entry 2 Pulse_Width = 501 is outside 0 or [10, 500] us"},
      {update(0, 100, 128), "update: channel entry 2 Pulse_Current = 128 is outside [0, 127] mA"},
      {update(0, 100, -1), "update: channel entry 2 Pulse_Current = -1 is outside [0, 127] mA"},
      {sm::Command{sm::UpdateFields{}}, "update: channel entries = 0 is outside [1, 8]"},
      {sm::Command{sm::UpdateFields{std::vector<sm::ChannelPulseFields>(9)}},
       "update: channel entries = 9 is outside [1, 8]"},
      {pulse(8, 100, 10), "single pulse: Channel_Number = 8 is outside [0, 7] (channel 1..8)"},
      {pulse(0, 5, 10), "single pulse: Pulse_Width = 5 is outside 0 or [10, 500] us"},
      {pulse(0, 100, 200), "single pulse: Pulse_Current = 200 is outside [0, 127] mA"},
  };
  for (const auto& c : cases) {
    const auto encoded = sm::encode(c.command);
    ASSERT_FALSE(encoded) << c.message;
    EXPECT_EQ(encoded.error(), c.message);
  }
  // the edges themselves are accepted
  EXPECT_TRUE(sm::encode(init(7, 0xFF, 0xFF, 9, 2045)));
  EXPECT_TRUE(sm::encode(update(2, 500, 127)));
  EXPECT_TRUE(sm::encode(update(0, 10, 0)));
  EXPECT_TRUE(sm::encode(update(0, 0, 0)));
  EXPECT_TRUE(sm::encode(pulse(7, 500, 127)));
  // an update that does not match its init's channel count
  EXPECT_EQ(sm::validateUpdateForInit(sm::UpdateFields{{{0, 100, 10}}}, kInit1),
            "update: 1 channel entries, the init's Channel_Stim = 0x13 selects 3");
}

TEST(ScienceMode1, ChecksumErrorsAreDetected) {
  // every other value of each example's checksum field is refused
  for (int check = 0; check < 8; ++check) {
    Bytes b = kInit1Bytes;
    b[0] = static_cast<uint8_t>((b[0] & ~0x1C) | (check << 2));
    EXPECT_EQ(static_cast<bool>(sm::decodeInit(b)), check == 5) << check;
  }
  for (int check = 0; check < 32; ++check) {
    Bytes u = kUpdateBytes;
    u[0] = static_cast<uint8_t>(0xA0 | check);
    EXPECT_EQ(static_cast<bool>(sm::decodeUpdate(u)), check == 27) << check;
    Bytes p = kPulse2Bytes;
    p[0] = static_cast<uint8_t>(0xE0 | check);
    EXPECT_EQ(static_cast<bool>(sm::decodeSinglePulse(p)), check == 25) << check;
  }
  Bytes b = kInit2Bytes;
  b[5] = 0x20;  // Main_Time 31 -> 32: the sum changes by one
  EXPECT_EQ(sm::decodeInit(b).error(), "init: checksum 6 in the packet, fields give 7");
  Bytes u = kUpdateBytes;
  u[3] = 0x35;  // first current 52 -> 53
  EXPECT_EQ(sm::decodeUpdate(u).error(), "update: checksum 27 in the packet, fields give 28");
  Bytes p = kPulse1Bytes;
  p[3] = 0x79;
  EXPECT_EQ(sm::decodeSinglePulse(p).error(),
            "single pulse: checksum 2 in the packet, fields give 3");
  // the parser reports them as frames with an error, not as commands
  sm::FrameParser parser;
  const auto frames = parser.feed(p);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_FALSE(frames[0].command);
  EXPECT_EQ(frames[0].kind, sm::CommandKind::single_pulse);
  EXPECT_NE(frames[0].error.find("checksum"), std::string::npos);
}

TEST(ScienceMode1, MainTimeFromFrequencyNeverStimulatesFaster) {
  EXPECT_EQ(sm::mainTimeForFrequency(40.0).value(), 48);  // t1 = 25 ms, exactly 40 Hz
  EXPECT_EQ(sm::mainTimeForFrequency(50.0).value(), 38);  // 20 ms
  EXPECT_EQ(sm::mainTimeForFrequency(20.0).value(), 98);  // 50 ms
  EXPECT_EQ(sm::mainTimeForFrequency(30.0).value(), 65);  // 33.5 ms
  EXPECT_NEAR(sm::frequencyOfMainTime(65), 29.8507, 1e-4);
  EXPECT_NEAR(sm::frequencyOfMainTime(48), 40.0, 1e-12);
  // over the whole range: not above the request, and one step shorter would be
  double worst_shortfall_Hz = 0.0;
  for (double f = 1.0; f <= 333.0; f += 0.0137) {
    const int mt = sm::mainTimeForFrequency(f).value();
    ASSERT_LE(sm::frequencyOfMainTime(mt), f * (1 + 1e-12)) << f;
    if (mt > sm::kMinMainTime) {
      ASSERT_GT(sm::frequencyOfMainTime(mt - 1), f) << f;
    }
    if (f <= 100.0) {
      worst_shortfall_Hz = std::max(worst_shortfall_Hz, f - sm::frequencyOfMainTime(mt));
    }
  }
  // at 20-60 Hz the loss is at most 1 - t1/(t1 + 0.5 ms): under 3 % at 60 Hz
  for (double f = 20.0; f <= 60.0; f += 0.01) {
    const double got = sm::frequencyOfMainTime(sm::mainTimeForFrequency(f).value());
    ASSERT_GE(got, f * 0.97) << f;
  }
  std::printf("Main_Time rounding: worst frequency shortfall over 1..100 Hz = %.3f Hz\n",
              worst_shortfall_Hz);
  for (double bad : {0.0, 0.5, 334.0, -40.0, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    EXPECT_FALSE(sm::mainTimeForFrequency(bad)) << bad;
  }
  EXPECT_EQ(sm::mainTimeForFrequency(400.0).error().substr(0, 24), "frequency = 400.000000 H");
}

TEST(ScienceMode1, MinimumGroupTimeFitsTheBusierModule) {
  EXPECT_EQ(sm::minimumGroupTime(0x01), 3);  // 3 ms is the shortest t2
  EXPECT_EQ(sm::minimumGroupTime(0x13), 3);  // 2 on A, 1 on B: 3 ms
  EXPECT_EQ(sm::minimumGroupTime(0x07), 6);  // 3 on A: 4.5 ms
  EXPECT_EQ(sm::minimumGroupTime(0x0F), 9);  // 4 on A: 6 ms
  EXPECT_EQ(sm::minimumGroupTime(0x3F), 9);  // the six FES Cycle channels on 1-6
  EXPECT_EQ(sm::minimumGroupTime(0xFF), 9);
  for (int mask = 1; mask < 256; ++mask) {
    const auto m = static_cast<uint8_t>(mask);
    const int gt = sm::minimumGroupTime(m);
    const sm::InitFields init{0, m, 0, gt, 48};
    EXPECT_EQ(sm::validateInit(init), "") << mask;
    if (gt > sm::kMinGroupTime) {
      EXPECT_NE(sm::validateInit({0, m, 0, gt - 1, 48}), "") << mask;
    }
  }
}

// random valid commands of every kind, encoded and decoded back
sm::Command randomCommand(std::mt19937& rng, int& update_channels) {
  auto pick = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  auto width = [&] { return pick(0, 9) == 0 ? 0 : pick(10, 500); };
  switch (pick(0, 3)) {
    case 0: {
      sm::InitFields init;
      init.channel_stim = static_cast<uint8_t>(pick(1, 255));
      init.channel_lf = static_cast<uint8_t>(init.channel_stim & pick(0, 255));
      init.n_factor = pick(0, 7);
      init.group_time = pick(sm::minimumGroupTime(init.channel_stim), 29);
      init.main_time =
          pick(static_cast<int>(sm::interPulseTime_ms(init.group_time) * 2.0 + 1), 2045);
      update_channels = sm::channelCount(init.channel_stim);
      return init;
    }
    case 1: {
      if (update_channels == 0) return sm::StopFields{};
      sm::UpdateFields update;
      for (int i = 0; i < update_channels; ++i) {
        update.channels.push_back({pick(0, 2), width(), pick(0, 127)});
      }
      return update;
    }
    case 2:
      return sm::StopFields{};
    default:
      return sm::SinglePulseFields{pick(0, 7), width(), pick(0, 127)};
  }
}

TEST(ScienceMode1, RandomCommandsSurviveRandomChunking) {
  std::mt19937 rng(20261217);
  int update_channels = 0;
  std::vector<sm::Command> commands;
  Bytes stream;
  for (int i = 0; i < 4000; ++i) {
    sm::Command c = randomCommand(rng, update_channels);
    auto bytes = sm::encode(c);
    ASSERT_TRUE(bytes) << bytes.error();
    stream.insert(stream.end(), bytes.value().begin(), bytes.value().end());
    commands.push_back(std::move(c));
  }
  for (int trial = 0; trial < 200; ++trial) {
    sm::FrameParser parser;
    std::vector<sm::ParsedFrame> frames;
    size_t at = 0;
    const int max_chunk = trial % 2 == 0 ? 3 : 64;
    while (at < stream.size()) {
      const size_t n =
          std::min(stream.size() - at,
                   static_cast<size_t>(std::uniform_int_distribution<int>(1, max_chunk)(rng)));
      parser.feed(std::span<const uint8_t>(stream.data() + at, n), frames);
      at += n;
    }
    ASSERT_EQ(frames.size(), commands.size());
    for (size_t i = 0; i < frames.size(); ++i) {
      ASSERT_TRUE(frames[i].command) << i << ": " << frames[i].error;
      ASSERT_EQ(*frames[i].command, commands[i]) << i;
    }
    EXPECT_EQ(parser.skippedBytes(), 0u);
  }
}

TEST(ScienceMode1, ParserNeverCrashesOnGarbageAndFindsFramesAgain) {
  std::mt19937 rng(4242);
  Bytes tail = kInit2Bytes;  // init, update, single pulse, stop after every garbage buffer
  tail.insert(tail.end(), kUpdateBytes.begin(), kUpdateBytes.end());
  tail.insert(tail.end(), kPulse1Bytes.begin(), kPulse1Bytes.end());
  tail.push_back(0xC0);
  long garbage_frames = 0;
  long garbage_commands = 0;
  for (int buffer = 0; buffer < 10000; ++buffer) {
    sm::FrameParser parser;
    if (buffer % 3 == 0) parser.setUpdateChannelCount(buffer % 9);
    Bytes data(static_cast<size_t>(std::uniform_int_distribution<int>(0, 120)(rng)));
    // half the buffers are uniform bytes, half mutated valid packets (more near-misses)
    for (auto& b : data) b = static_cast<uint8_t>(rng());
    if (buffer % 2 == 1) {
      Bytes mutated = kInit1Bytes;
      mutated.insert(mutated.end(), kUpdateBytes.begin(), kUpdateBytes.end());
      mutated.insert(mutated.end(), kPulse2Bytes.begin(), kPulse2Bytes.end());
      for (int flips = 0; flips < 3; ++flips) {
        mutated[rng() % mutated.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
      }
      data.insert(data.end(), mutated.begin(), mutated.end());
    }
    data.insert(data.end(), tail.begin(), tail.end());
    std::vector<sm::ParsedFrame> frames;
    size_t at = 0;
    while (at < data.size()) {
      const size_t n = std::min(data.size() - at, static_cast<size_t>(1 + rng() % 17));
      parser.feed(std::span<const uint8_t>(data.data() + at, n), frames);
      at += n;
    }
    ASSERT_GE(frames.size(), 4u);
    for (const auto& f : frames) {
      ASSERT_FALSE(f.bytes.empty());
      ASSERT_LE(f.bytes.size(), 25u);
      ASSERT_NE(f.bytes[0] & 0x80, 0);
      ASSERT_EQ(f.command.has_value(), f.error.empty());
    }
    garbage_frames += static_cast<long>(frames.size()) - 4;
    for (size_t i = 0; i + 4 < frames.size(); ++i) garbage_commands += frames[i].command ? 1 : 0;
    const size_t k = frames.size() - 4;
    ASSERT_TRUE(frames[k].command) << buffer << ": " << frames[k].error;
    EXPECT_EQ(std::get<sm::InitFields>(*frames[k].command), kInit2);
    ASSERT_TRUE(frames[k + 1].command) << buffer << ": " << frames[k + 1].error;
    EXPECT_EQ(std::get<sm::UpdateFields>(*frames[k + 1].command), kUpdate);
    EXPECT_EQ(frames[k + 2].bytes, kPulse1Bytes);
    EXPECT_TRUE(frames[k + 2].command);
    EXPECT_EQ(frames[k + 3].bytes, Bytes{0xC0});
    EXPECT_TRUE(frames[k + 3].command);
  }
  std::printf("garbage: %ld frames framed in 10000 buffers, %ld of them decoded as commands\n",
              garbage_frames, garbage_commands);
  EXPECT_GT(garbage_frames, 10000);  // the garbage was framed and refused, not skipped whole
}

TEST(ScienceMode1, DecodersTakeAnyLengthAndAnyBytes) {
  std::mt19937 rng(7);
  for (int i = 0; i < 20000; ++i) {
    Bytes b(static_cast<size_t>(rng() % 30));
    for (auto& x : b) x = static_cast<uint8_t>(rng());
    if (!b.empty() && i % 2 == 0) b[0] = static_cast<uint8_t>(0x80 | (b[0] & 0x7F));
    (void)sm::decodeInit(b);
    (void)sm::decodeUpdate(b);
    (void)sm::decodeStop(b);
    (void)sm::decodeSinglePulse(b);
  }
  EXPECT_EQ(sm::decodeInit(Bytes{}).error(), "init: 0 bytes, expected 6");
  EXPECT_EQ(sm::decodeUpdate(Bytes{0xA0, 0x00}).error(),
            "update: 2 bytes, expected 1 + 3 x (1..8)");
  EXPECT_EQ(sm::decodeSinglePulse(Bytes{0xE2, 0xA1, 0x48, 0x78}).error(),
            "single pulse: a byte after the first has bit 7 set");
  EXPECT_EQ(sm::decodeInit(kPulse1Bytes).error(), "init: 4 bytes, expected 6");
}

TEST(ScienceMode1, TruncatedPacketsAndUpdatesWithoutInitAreReported) {
  sm::FrameParser parser;
  Bytes data{0x94, 0x44, 0x62};  // init cut after 3 bytes
  data.insert(data.end(), kPulse1Bytes.begin(), kPulse1Bytes.end());
  data.insert(data.end(), kUpdateBytes.begin(), kUpdateBytes.end());  // no init seen yet
  data.push_back(0xC0);
  const auto frames = parser.feed(data);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[0].error, "init: truncated, 3 of 6 bytes before the next packet");
  EXPECT_TRUE(frames[1].command);
  EXPECT_EQ(frames[2].error, "update: no valid init before it, its channel count is unknown");
  EXPECT_EQ(parser.skippedBytes(), 12u);  // the update's body
  EXPECT_TRUE(frames[3].command);
}

}  // namespace
