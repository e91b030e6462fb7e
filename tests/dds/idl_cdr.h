#pragma once
/// @file
/// An independent decoder for tests: parses a subset of OMG IDL (modules, structs,
/// primitive members, `string`, members of other struct types; comments, `#` lines and
/// `@annotations` skipped) and walks a plain-CDR (XCDR1) sample of one of its structs,
/// listing every leaf field with its body offset and value. It shares no code with
/// vtpipe's encoders (no fastcdr): alignment, byte order and string rules are written
/// here from the CDR specification (OMG DDS-XTypes 1.3 §7.4.1 / CORBA 3.4 §9.3).

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace vtp::testing {

struct IdlMember {
  std::string type;  ///< primitive name or fully scoped struct name ("a::b::C")
  std::string name;
};

struct IdlStruct {
  std::string scoped_name;  ///< "geometry_msgs::msg::TwistStamped"
  std::vector<IdlMember> members;
};

/// Structs by fully scoped name. Throws std::runtime_error naming file and line on a
/// syntax error or an unknown member type.
std::map<std::string, IdlStruct> ParseIdlFile(const std::string& path);
std::map<std::string, IdlStruct> ParseIdl(const std::string& text, const std::string& origin);

/// rosidl's DDS type name of a message: "pkg::msg::Name" → "pkg::msg::dds_::Name_".
std::string Ros2DdsTypeName(const std::string& scoped_name);

struct CdrField {
  std::string path;        ///< "header.stamp.sec"
  std::string type;        ///< IDL primitive name
  std::size_t offset = 0;  ///< in the CDR body (after the 4-byte encapsulation)
  std::variant<std::int64_t, std::uint64_t, double, std::string> value;
};

/// Decodes `sample` (encapsulation header + body, CDR_BE or CDR_LE) as struct `type`.
/// Throws std::runtime_error for another encapsulation, a truncated body, a bad string
/// or trailing bytes beyond padding to 4.
std::vector<CdrField> DecodeCdr(const std::map<std::string, IdlStruct>& idl,
                                const std::string& type, std::span<const std::uint8_t> sample);

}  // namespace vtp::testing
