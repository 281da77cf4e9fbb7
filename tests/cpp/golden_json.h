// A small JSON reader for the golden files in tests/golden (STYLE.md pattern 6): enough of JSON
// for numbers, strings, booleans, null, arrays and objects. Test-only.
#pragma once

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace golden {

struct Json {
  enum class Type { Null, Bool, Number, String, Array, Object } type = Type::Null;
  bool b = false;
  double num = 0.0;
  std::string str;
  std::vector<Json> arr;
  std::map<std::string, Json> obj;

  bool has(const std::string& k) const { return type == Type::Object && obj.count(k) > 0; }
  const Json& operator[](const std::string& k) const {
    auto it = obj.find(k);
    if (type != Type::Object || it == obj.end()) throw std::runtime_error("golden: no key " + k);
    return it->second;
  }
  const Json& operator[](size_t i) const { return arr.at(i); }
  size_t size() const { return type == Type::Array ? arr.size() : obj.size(); }
  double number() const {
    if (type != Type::Number) throw std::runtime_error("golden: not a number");
    return num;
  }
  bool boolean() const { return type == Type::Bool && b; }
};

class Parser {
 public:
  explicit Parser(std::string text) : s_(std::move(text)) {}
  Json parse() {
    Json v = value();
    ws();
    if (p_ != s_.size()) fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("golden json: " + what + " at offset " + std::to_string(p_));
  }
  void ws() {
    while (p_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[p_]))) ++p_;
  }
  bool eat(char c) {
    ws();
    if (p_ < s_.size() && s_[p_] == c) {
      ++p_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected '") + c + "'");
  }
  std::string string_lit() {
    expect('"');
    std::string out;
    while (p_ < s_.size() && s_[p_] != '"') {
      char c = s_[p_++];
      if (c == '\\') {
        if (p_ >= s_.size()) fail("bad escape");
        const char e = s_[p_++];
        switch (e) {
          case 'n': out += '\n'; break;
          case 't': out += '\t'; break;
          case 'u': {  // keep non-ASCII escapes as '?': the files' text is descriptive only
            p_ += 4;
            out += '?';
            break;
          }
          default: out += e;
        }
      } else {
        out += c;
      }
    }
    expect('"');
    return out;
  }
  Json value() {
    ws();
    if (p_ >= s_.size()) fail("unexpected end");
    Json v;
    const char c = s_[p_];
    if (c == '{') {
      ++p_;
      v.type = Json::Type::Object;
      if (eat('}')) return v;
      do {
        ws();
        std::string k = string_lit();
        expect(':');
        v.obj[k] = value();
      } while (eat(','));
      expect('}');
    } else if (c == '[') {
      ++p_;
      v.type = Json::Type::Array;
      if (eat(']')) return v;
      do v.arr.push_back(value());
      while (eat(','));
      expect(']');
    } else if (c == '"') {
      v.type = Json::Type::String;
      v.str = string_lit();
    } else if (s_.compare(p_, 4, "true") == 0) {
      p_ += 4;
      v.type = Json::Type::Bool;
      v.b = true;
    } else if (s_.compare(p_, 5, "false") == 0) {
      p_ += 5;
      v.type = Json::Type::Bool;
    } else if (s_.compare(p_, 4, "null") == 0) {
      p_ += 4;
    } else {
      const char* begin = s_.c_str() + p_;
      char* end = nullptr;
      v.num = std::strtod(begin, &end);
      if (end == begin) fail("bad value");
      p_ += static_cast<size_t>(end - begin);
      v.type = Json::Type::Number;
    }
    return v;
  }
  std::string s_;
  size_t p_ = 0;
};

/// The directory of the golden files, found from this header's path.
inline std::string directory() {
  std::string here = __FILE__;  // .../tests/cpp/golden_json.h
  const auto cut = here.rfind("/cpp/");
  if (cut == std::string::npos) throw std::runtime_error("golden: cannot locate tests/golden");
  return here.substr(0, cut) + "/golden/";
}

inline Json load(const std::string& name) {
  std::ifstream in(directory() + name);
  if (!in) throw std::runtime_error("golden: cannot open " + directory() + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return Parser(ss.str()).parse();
}

}  // namespace golden
