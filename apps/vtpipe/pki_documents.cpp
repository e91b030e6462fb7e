#include "apps/vtpipe/pki_documents.h"

#include <sstream>

namespace vtp::cli {
namespace {

std::string Domains(const std::string& indent) {
  std::ostringstream out;
  out << indent << "<domains>\n"
      << indent << "  <id_range><min>" << kPkiMinDomain << "</min><max>" << kPkiMaxDomain
      << "</max></id_range>\n"
      << indent << "</domains>\n";
  return out.str();
}

/// `text` with &, < and > escaped for XML.
std::string Escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '&') {
      out += "&amp;";
    } else if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

std::string XmlTime(std::time_t t) {
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  return text;
}

std::string GovernanceXml() {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      << "<!-- Made by `vtpipe security init` (docs/security.md). -->\n"
      << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
      << "     xsi:noNamespaceSchemaLocation="
         "\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
      << "  <domain_access_rules>\n"
      << "    <domain_rule>\n"
      << Domains("      ")
      << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      << "      <enable_join_access_control>true</enable_join_access_control>\n"
      << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
      << "      <topic_access_rules>\n"
      << "        <topic_rule>\n"
      << "          <topic_expression>*</topic_expression>\n"
      << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
      << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
      << "          <enable_read_access_control>true</enable_read_access_control>\n"
      << "          <enable_write_access_control>true</enable_write_access_control>\n"
      << "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
      << "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
      << "        </topic_rule>\n"
      << "      </topic_access_rules>\n"
      << "    </domain_rule>\n"
      << "  </domain_access_rules>\n"
      << "</dds>\n";
  return out.str();
}

std::string PermissionsXml(const std::string& grant_name, const std::string& subject_name,
                           std::time_t not_before, std::time_t not_after,
                           const std::vector<std::string>& topics) {
  std::ostringstream topic_list;
  topic_list << "            <topics>\n";
  for (const std::string& topic : topics) {
    topic_list << "              <topic>" << Escaped(topic) << "</topic>\n";
  }
  topic_list << "            </topics>\n";
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      << "<!-- Made by `vtpipe security init` (docs/security.md). -->\n"
      << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
      << "     xsi:noNamespaceSchemaLocation="
         "\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
      << "  <permissions>\n"
      << "    <grant name=\"" << Escaped(grant_name) << "\">\n"
      << "      <subject_name>" << Escaped(subject_name) << "</subject_name>\n"
      << "      <validity>\n"
      << "        <not_before>" << XmlTime(not_before) << "</not_before>\n"
      << "        <not_after>" << XmlTime(not_after) << "</not_after>\n"
      << "      </validity>\n"
      << "      <allow_rule>\n"
      << Domains("        ") << "        <publish>\n"
      << topic_list.str() << "        </publish>\n"
      << "        <subscribe>\n"
      << topic_list.str() << "        </subscribe>\n"
      << "      </allow_rule>\n"
      << "      <default>DENY</default>\n"
      << "    </grant>\n"
      << "  </permissions>\n"
      << "</dds>\n";
  return out.str();
}

std::string OpensslConfig() {
  return "# Made by `vtpipe security init`: the certificates' extensions.\n"
         "[req]\n"
         "distinguished_name = dn\n"
         "prompt = no\n"
         "[dn]\n"
         "[v3_ca]\n"
         "basicConstraints = critical, CA:TRUE\n"
         "keyUsage = critical, keyCertSign, cRLSign, digitalSignature\n"
         "subjectKeyIdentifier = hash\n"
         "[v3_participant]\n"
         "basicConstraints = critical, CA:FALSE\n"
         "keyUsage = critical, digitalSignature, keyAgreement\n"
         "subjectKeyIdentifier = hash\n"
         "authorityKeyIdentifier = keyid\n";
}

}  // namespace vtp::cli
