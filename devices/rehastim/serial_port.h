#pragma once
// A POSIX (termios) serial port set up for the RehaStim1: 115200 baud, 8 data bits, no
// parity, 2 stop bits, RTS/CTS hardware flow control, raw bytes. Non-blocking file
// descriptor; every write and read has a timeout (poll), so nothing here can hang.
//
// Pseudo-terminals (the tests' fake stimulator): a pty slave has no modem lines, and
// Linux stores CRTSCTS in its termios without acting on it (other systems may refuse the
// bit). open() therefore verifies every setting by reading the termios back; on a pty a
// refused CRTSCTS is retried without it and recorded (hardwareFlowControl() false), on a
// real port it is an error. Errors name the device path.
//
// Threads: write() and read() may run on different threads at the same time (the fd is
// shared, each call is one poll + read/write); two concurrent writers must serialise
// themselves (RehaStimStimulator does, with its write mutex).
#include <chrono>
#include <cstdint>
#include <span>
#include <string>

#include "core/result.h"

namespace fes::devices {

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;

  // Opens and configures `path` (e.g. /dev/ttyUSB0, or a pty slave /dev/pts/N).
  static Result<SerialPort> open(const std::string& path);

  // Writes all bytes within `timeout` (a port held back by CTS or a full buffer times
  // out); "" when written, else why, naming the path.
  std::string write(std::span<const uint8_t> bytes, std::chrono::milliseconds timeout);
  // Reads up to buffer.size() bytes, waiting at most `timeout` for the first one; returns
  // the count (0 = timed out) or an error naming the path (hang-up, I/O error).
  Result<size_t> read(std::span<uint8_t> buffer, std::chrono::milliseconds timeout);
  // Discards received bytes not read yet (stale acknowledgements).
  void discardInput();

  bool isOpen() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  bool isPseudoTerminal() const { return pseudo_terminal_; }
  bool hardwareFlowControl() const { return hardware_flow_control_; }
  void close();

 private:
  int fd_ = -1;
  std::string path_;
  bool pseudo_terminal_ = false;
  bool hardware_flow_control_ = false;
};

}  // namespace fes::devices
