<?xml version="1.0" encoding="UTF-8"?>
<!--
  SPDX-License-Identifier: MIT
  mocap's DDS-Security governance (OMG DDS-Security 1.1, omg_shared_ca_governance.xsd; the element order is
  the schema's, which Fast DDS 2.9 requires). scripts/make-pki.sh signs it with the permissions CA into
  governance.p7s; every participant of the domains must use the same signed document. docs/security.md
  explains each choice.
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <!-- Only participants with a certificate of the identity CA take part at all. -->
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <!-- ... and only those whose signed permissions name this domain. -->
      <enable_join_access_control>true</enable_join_access_control>
      <!-- Endpoint discovery (topic names, types, QoS) and liveliness: encrypted. -->
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <!-- Every submessage of every topic is already encrypted below; a second pass over whole RTPS
           messages would hide only their header and timestamps. -->
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <!-- Who may read and write which topic: the permissions documents (config/security/permissions). -->
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <!-- Submessage protection: DATA with its key hash and inline QoS, HEARTBEAT, ACKNACK and GAP are
               encrypted and authenticated, so nobody outside can read samples or forge the reliability
               protocol. The payload is not encrypted a second time. -->
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
