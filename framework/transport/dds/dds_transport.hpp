#pragma once
/// @file
/// The Cyclone DDS transport (DESIGN §6). This header is the only one the rest of the framework
/// includes from framework/transport/dds; it names no DDS type.

#include <memory>
#include <string>

#include "transport/dds/security.hpp"
#include "transport/transport.hpp"

namespace rsoi::framework {

/// One DDS participant on `domain_id`, publishing and subscribing in `partition`; `handoff`: how
/// its writers reach Cyclone (a publisher thread, or within the tick). Throws std::runtime_error
/// with Cyclone's reason when the participant cannot be created (for example a CYCLONEDDS_URI
/// naming an interface this host does not have). `security`: a secured participant (DDS Security
/// with this identity and these permissions; security.hpp), else a plain one.
std::unique_ptr<RemoteTransport> CreateDdsTransport(int domain_id, const std::string& partition,
                                                    Handoff handoff = Handoff::kThread,
                                                    const ParticipantSecurity* security = nullptr);

}  // namespace rsoi::framework
