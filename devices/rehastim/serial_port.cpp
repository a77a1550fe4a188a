#include "rehastim/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace fes::devices {

namespace {

using Clock = std::chrono::steady_clock;

std::string errnoText(int error) { return std::strerror(error); }

int remainingMs(Clock::time_point deadline) {
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
  return left.count() <= 0 ? 0 : static_cast<int>(left.count());
}

// Unix98 pty slaves (/dev/pts/N) have majors 136-143 on Linux.
bool isPtySlave(int fd) {
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  const unsigned int dev_major = major(st.st_rdev);
  return dev_major >= 136 && dev_major <= 143;
}

void makeRaw8N2(termios& tio, bool rts_cts) {
  cfmakeraw(&tio);  // no echo, no line editing, no CR/LF mapping, 8 bits, no parity
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CRTSCTS);
  tio.c_cflag |= CS8 | CSTOPB | CLOCAL | CREAD;
  if (rts_cts) tio.c_cflag |= CRTSCTS;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);  // no XON/XOFF: binary data
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  cfsetispeed(&tio, B115200);
  cfsetospeed(&tio, B115200);
}

// What of our settings the port did not keep ("" = all kept).
std::string settingsNotKept(const termios& got, bool rts_cts) {
  if (cfgetospeed(&got) != B115200 || cfgetispeed(&got) != B115200) return "115200 baud";
  if ((got.c_cflag & CSIZE) != CS8) return "8 data bits";
  if ((got.c_cflag & PARENB) != 0) return "no parity";
  if ((got.c_cflag & CSTOPB) == 0) return "2 stop bits";
  if (rts_cts && (got.c_cflag & CRTSCTS) == 0) return "RTS/CTS flow control";
  return {};
}

}  // namespace

SerialPort::~SerialPort() { close(); }

SerialPort::SerialPort(SerialPort&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      pseudo_terminal_(other.pseudo_terminal_),
      hardware_flow_control_(other.hardware_flow_control_) {}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    pseudo_terminal_ = other.pseudo_terminal_;
    hardware_flow_control_ = other.hardware_flow_control_;
  }
  return *this;
}

void SerialPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Result<SerialPort> SerialPort::open(const std::string& path) {
  SerialPort port;
  port.path_ = path;
  port.fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (port.fd_ < 0) return Error{path + ": cannot open: " + errnoText(errno)};
  if (!isatty(port.fd_)) return Error{path + ": not a serial port (not a terminal)"};
  port.pseudo_terminal_ = isPtySlave(port.fd_);

  termios tio{};
  if (tcgetattr(port.fd_, &tio) != 0) {
    return Error{path + ": cannot read the port settings: " + errnoText(errno)};
  }
  for (const bool rts_cts : {true, false}) {
    termios wanted = tio;
    makeRaw8N2(wanted, rts_cts);
    termios got{};
    // tcsetattr succeeds when ANY change was made, so every setting is read back
    const bool set = tcsetattr(port.fd_, TCSANOW, &wanted) == 0;
    const int set_errno = errno;
    const bool read_back = tcgetattr(port.fd_, &got) == 0;
    const std::string missing = set && read_back ? settingsNotKept(got, rts_cts) : "?";
    if (missing.empty()) {
      port.hardware_flow_control_ = rts_cts;
      tcflush(port.fd_, TCIOFLUSH);
      return port;
    }
    // only a pty may go without RTS/CTS: it has no modem lines to flow-control with
    if (!rts_cts || !port.pseudo_terminal_) {
      if (!set) return Error{path + ": cannot set 115200 8N2 RTS/CTS: " + errnoText(set_errno)};
      return Error{path + ": the port refused " + missing + " (115200 8N2 RTS/CTS needed)"};
    }
  }
  return Error{path + ": cannot configure the port"};
}

std::string SerialPort::write(std::span<const uint8_t> bytes, std::chrono::milliseconds timeout) {
  if (fd_ < 0) return path_ + ": port not open";
  const auto deadline = Clock::now() + timeout;
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      return path_ + ": write failed: " + errnoText(errno);
    }
    pollfd pfd{fd_, POLLOUT, 0};
    const int wait_ms = remainingMs(deadline);
    if (wait_ms == 0) {
      return path_ + ": write timed out after " + std::to_string(timeout.count()) + " ms (" +
             std::to_string(done) + " of " + std::to_string(bytes.size()) + " bytes sent)";
    }
    const int r = poll(&pfd, 1, wait_ms);
    if (r < 0 && errno != EINTR) return path_ + ": poll failed: " + errnoText(errno);
    if (r > 0 && (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
      return path_ + ": device disconnected (hang-up on write)";
    }
  }
  return {};
}

Result<size_t> SerialPort::read(std::span<uint8_t> buffer, std::chrono::milliseconds timeout) {
  if (fd_ < 0) return Error{path_ + ": port not open"};
  const auto deadline = Clock::now() + timeout;
  bool hung_up = false;
  for (;;) {
    const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
    if (n > 0) return static_cast<size_t>(n);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      return Error{path_ + ": read failed: " + errnoText(errno)};
    }
    // a hung-up tty (other end closed, USB adapter pulled) reads 0 and polls readable
    // forever; the read above took what was still buffered
    if (hung_up) return Error{path_ + ": device disconnected (hang-up on read)"};
    const int wait_ms = remainingMs(deadline);
    if (wait_ms == 0) return size_t{0};
    pollfd pfd{fd_, POLLIN, 0};
    const int r = poll(&pfd, 1, wait_ms);
    if (r < 0 && errno != EINTR) return Error{path_ + ": poll failed: " + errnoText(errno)};
    if (r > 0 && (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) hung_up = true;
  }
}

void SerialPort::discardInput() {
  if (fd_ >= 0) tcflush(fd_, TCIFLUSH);
}

}  // namespace fes::devices
