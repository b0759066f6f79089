// Errors thrown by the engine. The CLI maps each kind to its exit code.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace subdiv {

// What went wrong, in the terms of the CLI's exit codes.
enum class ErrorKind {
  InvalidInput = 2,  // bad spec, data, option or a job too large for its limits
  Device = 3,        // no Vulkan device, out of device memory, device lost, ...
};

// Base of every error the engine throws; what() is a one-line message.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

// Bad input: the message names the field (e.g. "curves[3].points[7]") and what was expected.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(ErrorKind::InvalidInput, message) {}
};

// A job whose buffers exceed what it may hold; found before anything is allocated.
class CapacityError : public InputError {
 public:
  CapacityError(const std::string& message, std::uint64_t needed_bytes)
      : InputError(message), needed_bytes_(needed_bytes) {}
  std::uint64_t needed_bytes() const noexcept { return needed_bytes_; }

 private:
  std::uint64_t needed_bytes_;
};

// A device or run-time failure.
class DeviceError : public Error {
 public:
  explicit DeviceError(const std::string& message) : Error(ErrorKind::Device, message) {}
};

// A Vulkan call that returned an error: carries the call, the source location and the VkResult.
class VulkanError : public DeviceError {
 public:
  VulkanError(const std::string& call, const char* file, int line, int result);
  int result() const noexcept { return result_; }  // the VkResult, as an int

 private:
  int result_;
};

}  // namespace subdiv
