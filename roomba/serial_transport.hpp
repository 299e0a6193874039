#pragma once
// A real serial device through libserialport (USB-serial adapters, on-board UARTs).
#include <string>

#include "roomba/transport.hpp"

struct sp_port;

namespace mint::roomba {

class SerialTransport final : public Transport {
 public:
  // Opens `device` read/write, 8N1 at `baud`, no flow control; throws
  // TransportError with libserialport's reason.
  SerialTransport(const std::string& device, int baud);
  ~SerialTransport() override;
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  std::size_t write_some(const std::uint8_t* data, std::size_t n) override;
  std::size_t read_some(std::uint8_t* out, std::size_t max) override;
  std::size_t available() override;
  bool wait_readable(double timeout_s) override;
  std::string name() const override { return device_; }

 private:
  void check_alive();
  std::string device_;
  sp_port* port_ = nullptr;
};

}  // namespace mint::roomba
