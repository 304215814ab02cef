#pragma once
// The DDS participant both ends of the camera node's topics join (the driver and the node's
// emulator): Fast DDS's default transports, or UDP on the loopback alone with the loopback as
// discovery peer (no multicast needed) and socket buffers sized for images.

#include <memory>
#include <string>

#include "core/common/error.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
}

namespace rfgrasp::drivers::ros_camera {

/// Deletes a participant with everything it created.
struct ParticipantDeleter {
  void operator()(eprosima::fastdds::dds::DomainParticipant* p) const;
};
using ParticipantPtr =
    std::unique_ptr<eprosima::fastdds::dds::DomainParticipant, ParticipantDeleter>;

/// Joins `domain_id` as `name`; kUnavailable (the error starts with `who`) when it cannot.
Expected<ParticipantPtr> createParticipant(int domain_id, bool localhost_only,
                                           const std::string& name, const std::string& who);

}  // namespace rfgrasp::drivers::ros_camera
