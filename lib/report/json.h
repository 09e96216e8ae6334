// Minimal JSON writer: objects, arrays, strings, numbers (NaN/Inf as null).
#ifndef PGLOC_REPORT_JSON_H_
#define PGLOC_REPORT_JSON_H_

#include <string>
#include <vector>

namespace pgloc {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(const std::string& key);
  JsonWriter& String(const std::string& value);
  JsonWriter& Number(double value, int precision = 6);
  JsonWriter& Int(long long value);
  JsonWriter& Bool(bool value);
  std::string str() const { return out_ + "\n"; }

 private:
  void Separator();
  std::string out_;
  std::vector<bool> first_;  // per open container: no element yet
  bool after_key_ = false;
};

std::string JsonEscape(const std::string& s);

}  // namespace pgloc

#endif  // PGLOC_REPORT_JSON_H_
