#pragma once
// Test peers of the OpenIGTLink bridge: the reference example programs as child processes, and a
// raw socket for sending hand-broken messages.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rsoi::igtl_test {

/// A free loopback TCP port (bound and released; the kernel hands out each ephemeral port once
/// before reusing it, so parallel tests do not collide).
int FreePort();
/// True once 127.0.0.1:port is listening (read from /proc/net/tcp, so no connection is made);
/// false after `timeout_s` (a hang guard, not a measurement).
bool WaitListening(int port, double timeout_s);

/// A child process with stdout and stderr written to `log`.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::filesystem::path& log);
  ~Child();
  /// Exit status, or -1 if it has not exited within `timeout_s` (then it is killed).
  int Wait(double timeout_s);
  void Kill();
  std::string Output() const;

 private:
  pid_t pid_ = -1;
  std::filesystem::path log_;
};

/// A socket listening on 127.0.0.1:port (another program holding the port).
class Listener {
 public:
  explicit Listener(int port);
  ~Listener();

 private:
  int fd_ = -1;
};

/// A plain TCP connection to 127.0.0.1:port.
class RawPeer {
 public:
  explicit RawPeer(int port);
  ~RawPeer();
  bool connected() const { return fd_ >= 0; }
  void Send(const std::vector<std::uint8_t>& bytes);
  /// The next `n` bytes (fewer if the connection closed or `timeout_s` passed).
  std::vector<std::uint8_t> Read(std::size_t n, double timeout_s);
  /// Everything the bridge sent until it closed the connection or `timeout_s` passed.
  std::vector<std::uint8_t> ReadAll(double timeout_s);
  /// True if the bridge closed the connection within `timeout_s`.
  bool ClosedByPeer(double timeout_s);
  void Close();

 private:
  int fd_ = -1;
};

/// Packed messages made with libOpenIGTLink, for breaking on purpose.
std::vector<std::uint8_t> PackedTransform(const char* device, const float matrix[12]);
std::vector<std::uint8_t> PackedString(const char* device, const char* text);
/// Rewrites the header's type name or body size (the CRC covers the body only).
void SetType(std::vector<std::uint8_t>& message, const char* type);
void SetBodySize(std::vector<std::uint8_t>& message, std::uint64_t size);

std::string Slurp(const std::filesystem::path& p);
int Count(const std::string& text, const std::string& what);

}  // namespace rsoi::igtl_test
