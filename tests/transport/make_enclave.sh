#!/usr/bin/env bash
# Makes an sros2-style DDS Security enclave for the tests, with openssl only:
#   make_enclave.sh DIR SUBJECT_CN
# DIR gets identity_ca.cert.pem, cert.pem, key.pem, permissions_ca.cert.pem, governance.p7s and
# permissions.p7s: one P-256 CA for identity and permissions, a participant certificate for
# CN=SUBJECT_CN, a governance that encrypts discovery and data on every domain, and permissions that
# let that subject publish and subscribe everything.
set -euo pipefail
dir=$1
cn=$2
mkdir -p "$dir"
cd "$dir"
openssl ecparam -name prime256v1 -genkey -noout -out ca.key.pem
openssl req -x509 -new -key ca.key.pem -out ca.cert.pem -days 3650 -sha256 -subj "/CN=ndtloc test CA"
openssl ecparam -name prime256v1 -genkey -noout -out key.pem
openssl req -new -key key.pem -out participant.csr -subj "/CN=${cn}"
openssl x509 -req -in participant.csr -CA ca.cert.pem -CAkey ca.key.pem -CAcreateserial -out cert.pem -days 3650 \
  -sha256 2>/dev/null
cp ca.cert.pem identity_ca.cert.pem
cp ca.cert.pem permissions_ca.cert.pem
cat > governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
cat > permissions.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${cn}">
      <subject_name>CN=${cn}</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2040-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
openssl smime -sign -in governance.xml -text -out governance.p7s -signer ca.cert.pem -inkey ca.key.pem
openssl smime -sign -in permissions.xml -text -out permissions.p7s -signer ca.cert.pem -inkey ca.key.pem
