// DDS Security with an sros2 enclave: authentication (PKI-DH), access control (signed governance
// and permissions), encryption (AES-GCM-GMAC) - the builtin plugins, as rmw_fastrtps sets them.
#include <filesystem>
#include <stdexcept>

#include "dds_qos.hpp"

namespace ndtloc::transport::detail {

void add_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& enclave) {
  namespace fs = std::filesystem;
  const fs::path dir(enclave);
  auto file = [&](const char* name) {
    const fs::path p = dir / name;
    if (!fs::is_regular_file(p))
      throw std::runtime_error("dds security: enclave " + enclave + " has no " + name);
    return "file://" + fs::absolute(p).string();
  };
  auto& props = qos.properties().properties();
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file("identity_ca.cert.pem"));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file("cert.pem"));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file("key.pem"));
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file("permissions_ca.cert.pem"));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file("permissions.p7s"));
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace ndtloc::transport::detail
