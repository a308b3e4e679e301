#include "indexer/index/work_result.h"

#include <cstring>
#include <stdexcept>

namespace textile::index {
namespace {

template <typename T>
void Put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));
}
void PutString(std::string* out, const std::string& s) {
  Put<uint64_t>(out, s.size());
  out->append(s);
}

class Reader {
 public:
  explicit Reader(std::string_view b) : b_(b) {}
  template <typename T>
  T Get() {
    Need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string String() {
    const auto n = Get<uint64_t>();
    Need(n);
    std::string s(b_.substr(pos_, n));
    pos_ += n;
    return s;
  }

 private:
  void Need(size_t n) const {
    if (b_.size() - pos_ < n) throw std::runtime_error("WorkResult: truncated message");
  }
  std::string_view b_;
  size_t pos_ = 0;
};

}  // namespace

std::string WorkResult::Serialize() const {
  std::string out;
  Put(&out, index);
  Put(&out, static_cast<int32_t>(status));
  Put(&out, pixels);
  Put(&out, static_cast<int32_t>(rank));
  Put(&out, times);
  PutString(&out, stage);
  PutString(&out, cause);
  PutString(&out, content_hash);
  PutString(&out, records);
  return out;
}

WorkResult WorkResult::Parse(std::string_view bytes) {
  Reader in(bytes);
  WorkResult r;
  r.index = in.Get<int64_t>();
  r.status = static_cast<WorkStatus>(in.Get<int32_t>());
  r.pixels = in.Get<int64_t>();
  r.rank = in.Get<int32_t>();
  r.times = in.Get<StageTimes>();
  r.stage = in.String();
  r.cause = in.String();
  r.content_hash = in.String();
  r.records = in.String();
  return r;
}

}  // namespace textile::index
