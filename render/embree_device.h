// Module-private (render/*.cpp only): an Embree device and its error
// reporting, shared by the Renderer and the VisibilityScene.
#pragma once

#include <embree3/rtcore.h>

#include <mutex>
#include <string>

namespace ae {

class EmbreeDevice {
 public:
  // A device for Embree's kernel set `isa` ("avx2", ...). Throws
  // ae::Error(kInternal) when Embree cannot make one.
  explicit EmbreeDevice(const std::string& isa);
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice get() const { return device_; }
  // Throws ae::Error(kInternal) "embree: WHAT failed: error N (Embree's first
  // message)" when the device has recorded an error.
  void Check(const std::string& what);

 private:
  RTCDevice device_ = nullptr;
  std::mutex mutex_;
  std::string message_;  // Embree's first error message
};

}  // namespace ae
