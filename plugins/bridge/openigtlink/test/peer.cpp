#include "peer.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include <igtlStringMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_header.h>

namespace rsoi::igtl_test {
namespace {
double Seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

bool WaitListening(int port, double timeout_s) {
  char want[32];
  std::snprintf(want, sizeof want, ":%04X", port);
  const double until = Seconds() + timeout_s;
  do {
    std::ifstream in("/proc/net/tcp");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string slot, local, remote, state;
      f >> slot >> local >> remote >> state;
      if (state == "0A" && local.size() > 5 && local.substr(local.size() - 5) == want) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  } while (Seconds() < until);
  return false;
}

Child::Child(const std::vector<std::string>& argv, const std::filesystem::path& log) : log_(log) {
  pid_ = fork();
  if (pid_ == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
}

Child::~Child() { Kill(); }

int Child::Wait(double timeout_s) {
  if (pid_ < 0) return -1;
  const double until = Seconds() + timeout_s;
  int status = 0;
  while (Seconds() < until) {
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Kill();
  return -1;
}

void Child::Kill() {
  if (pid_ < 0) return;
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

std::string Child::Output() const { return Slurp(log_); }

Listener::Listener(int port) {
  fd_ = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
  listen(fd_, 1);
}

Listener::~Listener() { close(fd_); }

RawPeer::RawPeer(int port) {
  fd_ = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) Close();
}

RawPeer::~RawPeer() { Close(); }

void RawPeer::Close() {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
}

void RawPeer::Send(const std::vector<std::uint8_t>& bytes) {
  std::size_t off = 0;
  while (fd_ >= 0 && off < bytes.size()) {
    const ssize_t n = send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return;
    off += static_cast<std::size_t>(n);
  }
}

std::vector<std::uint8_t> RawPeer::Read(std::size_t n, double timeout_s) {
  std::vector<std::uint8_t> got(n);
  std::size_t have = 0;
  const double until = Seconds() + timeout_s;
  while (fd_ >= 0 && have < n && Seconds() < until) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, 10) <= 0) continue;
    const ssize_t r = recv(fd_, got.data() + have, n - have, 0);
    if (r <= 0) break;
    have += static_cast<std::size_t>(r);
  }
  got.resize(have);
  return got;
}

std::vector<std::uint8_t> RawPeer::ReadAll(double timeout_s) {
  std::vector<std::uint8_t> all;
  const double until = Seconds() + timeout_s;
  while (fd_ >= 0 && Seconds() < until) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, 10) <= 0) continue;
    std::uint8_t buf[65536];
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) break;
    all.insert(all.end(), buf, buf + n);
  }
  return all;
}

bool RawPeer::ClosedByPeer(double timeout_s) {
  const double until = Seconds() + timeout_s;
  while (fd_ >= 0 && Seconds() < until) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, 10) <= 0) continue;
    std::uint8_t buf[4096];
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) return true;
  }
  return false;
}

namespace {
std::vector<std::uint8_t> Bytes(igtl::MessageBase* m) {
  m->Pack();
  const auto* p = static_cast<const std::uint8_t*>(m->GetPackPointer());
  return {p, p + m->GetPackSize()};
}
template <class F>
void EditHeader(std::vector<std::uint8_t>& message, F edit) {
  igtl_header h;
  std::memcpy(&h, message.data(), sizeof h);
  igtl_header_convert_byte_order(&h);
  edit(h);
  igtl_header_convert_byte_order(&h);
  std::memcpy(message.data(), &h, sizeof h);
}
}  // namespace

std::vector<std::uint8_t> PackedTransform(const char* device, const float matrix[12]) {
  auto m = igtl::TransformMessage::New();
  m->SetDeviceName(device);
  igtl::Matrix4x4 t;
  igtl::IdentityMatrix(t);
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 3; ++r) t[r][c] = matrix[3 * c + r];
  }
  m->SetMatrix(t);
  return Bytes(m);
}

std::vector<std::uint8_t> PackedString(const char* device, const char* text) {
  auto m = igtl::StringMessage::New();
  m->SetDeviceName(device);
  m->SetString(text);
  return Bytes(m);
}

void SetType(std::vector<std::uint8_t>& message, const char* type) {
  EditHeader(message, [&](igtl_header& h) {
    std::memset(h.name, 0, sizeof h.name);
    std::memcpy(h.name, type, std::min(std::strlen(type), sizeof h.name));
  });
}

void SetBodySize(std::vector<std::uint8_t>& message, std::uint64_t size) {
  EditHeader(message, [&](igtl_header& h) { h.body_size = size; });
}

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

}  // namespace rsoi::igtl_test
