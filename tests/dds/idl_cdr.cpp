#include "tests/dds/idl_cdr.h"

#include <cctype>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace vtp::testing {
namespace {

struct Token {
  std::string text;
  int line = 0;
};

std::vector<Token> Tokenize(const std::string& text) {
  std::vector<Token> tokens;
  int line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      i += 2;
      while (i + 1 < text.size() && !(text[i] == '*' && text[i + 1] == '/')) {
        if (text[i] == '\n') ++line;
        ++i;
      }
      i += 2;
    } else if (c == '#') {  // preprocessor line
      while (i < text.size() && text[i] != '\n') ++i;
    } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':') {
      std::size_t j = i;
      while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) ||
                                 text[j] == '_' || text[j] == ':')) {
        ++j;
      }
      tokens.push_back({text.substr(i, j - i), line});
      i = j;
    } else {
      tokens.push_back({std::string(1, c), line});
      ++i;
    }
  }
  return tokens;
}

const std::map<std::string, std::size_t>& PrimitiveSizes() {
  static const std::map<std::string, std::size_t> sizes = {
      {"boolean", 1}, {"octet", 1},  {"char", 1},   {"int8", 1},   {"uint8", 1},
      {"int16", 2},   {"uint16", 2}, {"int32", 4},  {"uint32", 4}, {"int64", 8},
      {"uint64", 8},  {"float", 4},  {"double", 8}, {"string", 0},
  };
  return sizes;
}

std::string Join(const std::vector<std::string>& scope, const std::string& name) {
  std::string out;
  for (const auto& s : scope) out += s + "::";
  return out + name;
}

class Parser {
 public:
  Parser(std::vector<Token> tokens, std::string origin)
      : tokens_(std::move(tokens)), origin_(std::move(origin)) {}

  std::map<std::string, IdlStruct> Run() {
    while (pos_ < tokens_.size()) Definition();
    return std::move(structs_);
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    const int line = pos_ < tokens_.size() ? tokens_[pos_].line : tokens_.back().line;
    throw std::runtime_error(origin_ + ":" + std::to_string(line) + ": " + what);
  }
  const std::string& Peek() const {
    if (pos_ >= tokens_.size()) Fail("unexpected end of file");
    return tokens_[pos_].text;
  }
  std::string Next() {
    std::string t = Peek();
    ++pos_;
    return t;
  }
  void Expect(const std::string& t) {
    if (Peek() != t) Fail("expected '" + t + "', got '" + Peek() + "'");
    ++pos_;
  }
  void SkipAnnotations() {
    while (pos_ < tokens_.size() && Peek() == "@") {
      ++pos_;
      Next();  // annotation name
      if (pos_ < tokens_.size() && Peek() == "(") {
        int depth = 0;
        do {
          const std::string t = Next();
          if (t == "(") ++depth;
          if (t == ")") --depth;
        } while (depth > 0);
      }
    }
  }

  void Definition() {
    SkipAnnotations();
    const std::string keyword = Next();
    if (keyword == "module") {
      scope_.push_back(Next());
      Expect("{");
      while (Peek() != "}") Definition();
      Expect("}");
      Expect(";");
      scope_.pop_back();
    } else if (keyword == "struct") {
      IdlStruct s;
      s.scoped_name = Join(scope_, Next());
      Expect("{");
      while (true) {
        SkipAnnotations();
        if (Peek() == "}") break;
        IdlMember m;
        m.type = ResolveType(Next());
        m.name = Next();
        Expect(";");
        s.members.push_back(m);
      }
      Expect("}");
      Expect(";");
      structs_[s.scoped_name] = s;
    } else {
      Fail("unsupported definition '" + keyword + "'");
    }
  }

  // A primitive, or a struct defined above: absolute, or relative to an enclosing scope.
  std::string ResolveType(const std::string& name) {
    if (PrimitiveSizes().count(name)) return name;
    for (std::size_t n = scope_.size() + 1; n-- > 0;) {
      const std::string candidate =
          Join(std::vector<std::string>(scope_.begin(), scope_.begin() + n), name);
      if (structs_.count(candidate)) return candidate;
    }
    --pos_;
    Fail("unknown type '" + name + "'");
  }

  std::vector<Token> tokens_;
  std::string origin_;
  std::size_t pos_ = 0;
  std::vector<std::string> scope_;
  std::map<std::string, IdlStruct> structs_;
};

class Walker {
 public:
  Walker(const std::map<std::string, IdlStruct>& idl, std::span<const std::uint8_t> body,
         bool little_endian)
      : idl_(idl), body_(body), little_endian_(little_endian) {}

  void Struct(const std::string& type, const std::string& prefix, std::vector<CdrField>& out) {
    const auto found = idl_.find(type);
    if (found == idl_.end()) throw std::runtime_error("no struct '" + type + "' in the IDL");
    for (const IdlMember& m : found->second.members) {
      const std::string path = prefix.empty() ? m.name : prefix + "." + m.name;
      if (idl_.count(m.type)) {
        Struct(m.type, path, out);
      } else {
        out.push_back(Leaf(m.type, path));
      }
    }
  }

  std::size_t position() const { return pos_; }

 private:
  // Primitives align to their own size, counted from the start of the body.
  void Align(std::size_t size) { pos_ = (pos_ + size - 1) / size * size; }

  std::uint64_t ReadUnsigned(std::size_t size, const std::string& path) {
    Align(size);
    if (pos_ + size > body_.size()) {
      throw std::runtime_error("sample ends inside '" + path + "' (offset " + std::to_string(pos_) +
                               ", body " + std::to_string(body_.size()) + " bytes)");
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < size; ++i) {
      const std::uint64_t byte = body_[pos_ + i];
      v |= little_endian_ ? byte << (8 * i) : byte << (8 * (size - 1 - i));
    }
    pos_ += size;
    return v;
  }

  CdrField Leaf(const std::string& type, const std::string& path) {
    CdrField f;
    f.path = path;
    f.type = type;
    if (type == "string") {
      const std::uint64_t length = ReadUnsigned(4, path);  // includes the NUL
      f.offset = pos_ - 4;
      if (length == 0 || pos_ + length > body_.size()) {
        throw std::runtime_error("bad length " + std::to_string(length) + " of string '" + path +
                                 "'");
      }
      if (body_[pos_ + length - 1] != 0) {
        throw std::runtime_error("string '" + path + "' is not NUL-terminated");
      }
      f.value = std::string(reinterpret_cast<const char*>(body_.data() + pos_), length - 1);
      pos_ += length;
      return f;
    }
    const std::size_t size = PrimitiveSizes().at(type);
    Align(size);
    f.offset = pos_;
    const std::uint64_t bits = ReadUnsigned(size, path);
    if (type == "double") {
      double d;
      std::memcpy(&d, &bits, 8);
      f.value = d;
    } else if (type == "float") {
      const auto b32 = static_cast<std::uint32_t>(bits);
      float v;
      std::memcpy(&v, &b32, 4);
      f.value = static_cast<double>(v);
    } else if (type.rfind("int", 0) == 0) {
      const int shift = static_cast<int>(64 - 8 * size);
      f.value = static_cast<std::int64_t>(bits << shift) >> shift;  // sign-extend
    } else {
      f.value = bits;
    }
    return f;
  }

  const std::map<std::string, IdlStruct>& idl_;
  std::span<const std::uint8_t> body_;
  bool little_endian_;
  std::size_t pos_ = 0;
};

}  // namespace

std::map<std::string, IdlStruct> ParseIdl(const std::string& text, const std::string& origin) {
  std::vector<Token> tokens = Tokenize(text);
  if (tokens.empty()) throw std::runtime_error(origin + ": no definitions");
  return Parser(std::move(tokens), origin).Run();
}

std::map<std::string, IdlStruct> ParseIdlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open IDL file " + path);
  std::stringstream text;
  text << in.rdbuf();
  return ParseIdl(text.str(), path);
}

std::string Ros2DdsTypeName(const std::string& scoped_name) {
  const std::size_t cut = scoped_name.rfind("::");
  if (cut == std::string::npos) return scoped_name + "_";
  return scoped_name.substr(0, cut) + "::dds_::" + scoped_name.substr(cut + 2) + "_";
}

std::vector<CdrField> DecodeCdr(const std::map<std::string, IdlStruct>& idl,
                                const std::string& type, std::span<const std::uint8_t> sample) {
  if (sample.size() < 4) throw std::runtime_error("sample shorter than its encapsulation");
  if (sample[0] != 0 || sample[1] > 1) {
    throw std::runtime_error("not plain CDR: encapsulation " + std::to_string(sample[0]) + " " +
                             std::to_string(sample[1]));
  }
  Walker walker(idl, sample.subspan(4), sample[1] == 1);
  std::vector<CdrField> fields;
  walker.Struct(type, "", fields);
  const std::size_t body = sample.size() - 4;
  if (body - walker.position() >= 4) {
    throw std::runtime_error(std::to_string(body - walker.position()) +
                             " bytes after the last field of " + type);
  }
  return fields;
}

}  // namespace vtp::testing
