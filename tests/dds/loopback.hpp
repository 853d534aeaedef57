// SPDX-License-Identifier: MIT
#pragma once
// A Cyclone DDS domain for tests that stays on this machine: the loopback interface only, no
// multicast, discovery by unicast to 127.0.0.1, a domain id taken from the process id and topic
// names that carry it, so parallel ctest runs neither see nor disturb each other. Shared memory
// (iceoryx, compiled into Debian's libddsc) stays at its default, off; Cyclone writes no log
// file unless tracing is enabled, which this config does not do.
#include <dds/dds.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

namespace dds_test {

/// The configuration (Cyclone 0.10 element names, see dds/ddsi/ddsi_cfgelems.h). "any" applies
/// it to whichever domain id is created with it. ParticipantIndex auto with unicast discovery:
/// each participant takes the lowest free port pair, peers are probed on the first
/// MaxAutoParticipantIndex ones.
inline constexpr const char* kLoopbackConfig =
    "<CycloneDDS><Domain id=\"any\">"
    "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "</Domain></CycloneDDS>";

/// 100 + pid % 100: distinct for concurrently running test processes (short of a pid clash
/// modulo 100, which uniqueTopicName also covers) and clear of the ROS default domain 0.
[[nodiscard]] inline dds_domainid_t loopbackDomainId() {
    return static_cast<dds_domainid_t>(100 + static_cast<std::uint32_t>(getpid()) % 100u);
}

/// For a test that starts another process speaking DDS (earshot-node): sets CYCLONEDDS_URI to
/// the loopback config, which that process inherits. Cyclone reads it when a process creates its
/// first domain implicitly (dds_create_participant), so call it before any DDS call.
inline void setLoopbackEnvironment() { setenv("CYCLONEDDS_URI", kLoopbackConfig, 1); }

/// "rt/earshot_test_<pid>_<base>": the ROS topic prefix, and this process's id so that no other
/// test process can match it even in the same domain.
[[nodiscard]] inline std::string uniqueTopicName(std::string_view base) {
    std::string name = "rt/earshot_test_" + std::to_string(getpid()) + "_";
    name.append(base);
    return name;
}

/// The loopback domain, created explicitly with kLoopbackConfig (CYCLONEDDS_URI does not matter
/// to it), and one participant in it. The destructor deletes the domain and so every entity
/// created under it. ok() false: creation failed, domain() / participant() hold the error code.
class LoopbackDomain {
public:
    LoopbackDomain() : domainId_(loopbackDomainId()) {
        domain_ = dds_create_domain(domainId_, kLoopbackConfig);
        participant_ = domain_ < 0 ? domain_ : dds_create_participant(domainId_, nullptr, nullptr);
    }
    ~LoopbackDomain() {
        if (domain_ > 0) (void)dds_delete(domain_);
    }
    LoopbackDomain(const LoopbackDomain&) = delete;
    LoopbackDomain& operator=(const LoopbackDomain&) = delete;

    [[nodiscard]] bool ok() const { return domain_ > 0 && participant_ > 0; }
    [[nodiscard]] dds_entity_t domain() const { return domain_; }
    [[nodiscard]] dds_entity_t participant() const { return participant_; }
    [[nodiscard]] dds_domainid_t domainId() const { return domainId_; }

private:
    dds_domainid_t domainId_;
    dds_entity_t domain_ = 0;
    dds_entity_t participant_ = 0;
};

}  // namespace dds_test
