#include "render/embree_device.h"

#include "decoder/error.h"

namespace ae {

EmbreeDevice::EmbreeDevice(const std::string& isa) {
  const std::string config = "isa=" + isa;
  device_ = rtcNewDevice(config.c_str());
  if (!device_)
    throw InternalError("embree: rtcNewDevice failed: error " +
                        std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(
      device_,
      [](void* user, RTCError, const char* str) {
        EmbreeDevice* self = static_cast<EmbreeDevice*>(user);
        std::lock_guard<std::mutex> lock(self->mutex_);
        if (self->message_.empty() && str) self->message_ = str;
      },
      this);
}

EmbreeDevice::~EmbreeDevice() {
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeDevice::Check(const std::string& what) {
  const RTCError code = rtcGetDeviceError(device_);
  if (code == RTC_ERROR_NONE) return;
  std::string message;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    message = message_;
  }
  throw InternalError("embree: " + what + " failed: error " +
                      std::to_string(static_cast<int>(code)) +
                      (message.empty() ? "" : " (" + message + ")"));
}

}  // namespace ae
