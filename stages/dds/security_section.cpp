#include "stages/dds/security_section.h"

#include <string>

#include "dds/security.h"
#include "stages/dds/dds_publish.h"
#include "stages/dds/dds_subscribe.h"

namespace vtp::io {
namespace {

const dds::SecurityKey* KeyNamed(std::string_view name) {
  for (const dds::SecurityKey& key : dds::kSecurityKeys) {
    if (key.key == name) return &key;
  }
  return nullptr;
}

bool SetsOwnSecurity(const StageConfig& stage) {
  if (!stage.params.IsMap()) return false;
  for (const dds::SecurityKey& key : dds::kSecurityKeys) {
    if (stage.params[std::string(key.stage_param)]) return true;
  }
  return false;
}

void ExpandSecurity(const YAML::Node& node, SectionContext& context) {
  if (!node.IsMap()) {
    context.Problem(node,
                    "'security' must be a map {identity_ca, certificate, private_key, "
                    "permissions_ca, governance, permissions} of file paths");
    return;
  }
  dds::SecurityConfig config;
  bool readable = true;
  for (const auto& kv : node) {
    const std::string name = kv.first.Scalar();
    const dds::SecurityKey* key = KeyNamed(name);
    if (key == nullptr) {
      context.Problem(kv.first, "unknown key 'security." + name +
                                    "'; allowed: identity_ca, certificate, private_key, "
                                    "permissions_ca, governance, permissions");
      readable = false;
      continue;
    }
    if (!SectionContext::Scalar(kv.second, config.*key->member) || (config.*key->member).empty()) {
      context.Problem(kv.second, "security." + name + " must be a file path");
      readable = false;
    }
  }
  if (!readable) return;
  try {
    dds::CheckSecurityFiles(config, dds::SectionFieldName);
  } catch (const ConfigError& e) {
    // Reported at the key whose file is bad (the section itself for a missing key).
    const std::string prefix = "security.";
    const std::string key =
        e.field().rfind(prefix, 0) == 0 ? e.field().substr(prefix.size()) : e.field();
    const YAML::Node at = node[key];
    context.Problem(at ? at : node, e.what());
    return;
  }
  for (StageConfig& stage : context.config().stages) {
    if (stage.kind != DdsPublish::kKind && stage.kind != DdsSubscribe::kKind) continue;
    if (SetsOwnSecurity(stage)) continue;
    if (!stage.params.IsMap()) stage.params = YAML::Node(YAML::NodeType::Map);
    for (const dds::SecurityKey& key : dds::kSecurityKeys) {
      stage.params[std::string(key.stage_param)] = node[std::string(key.key)];
    }
  }
}

}  // namespace

GraphSection SecuritySection() {
  return {"security",
          "{identity_ca, certificate, private_key, permissions_ca, governance, permissions}: "
          "DDS Security files for every DdsPublish and DdsSubscribe (docs/security.md)",
          ExpandSecurity};
}

}  // namespace vtp::io
