#include "formats/line_reader.hpp"

#include <zlib.h>

#include <cstring>
#include <vector>

namespace apvt {

struct LineReader::Impl {
  gzFile f = nullptr;
  bool failed = false;
  bool in_memory = false;
  std::string text;  // open_text(): the whole content, read from `at`
  size_t at = 0;
  // File input: a chunk of decompressed (or plain) bytes, consumed from `pos`. Lines are cut
  // here with memchr rather than by gzgets, which copies byte by byte into a short buffer.
  std::vector<char> chunk = std::vector<char>(1 << 17);
  size_t pos = 0, len = 0;
  ~Impl() {
    if (f) gzclose(f);
  }
};

LineReader::LineReader() = default;
LineReader::~LineReader() = default;

bool LineReader::open(const std::string &path) {
  impl_ = std::make_unique<Impl>();
  path_ = path;
  line_no_ = 0;
  impl_->f = gzopen(path.c_str(), "rb");
  if (!impl_->f) return false;
  // The default 8 kB buffer costs measurable time on 100 MB day files.
  gzbuffer(impl_->f, 1 << 17);
  return true;
}

void LineReader::open_text(const std::string &name, std::string text) {
  impl_ = std::make_unique<Impl>();
  path_ = name;
  line_no_ = 0;
  has_pending_ = false;
  impl_->in_memory = true;
  impl_->text = std::move(text);
}

bool LineReader::failed() const {
  return impl_ && impl_->failed;
}

bool LineReader::next(std::string &line) {
  if (has_pending_) {
    has_pending_ = false;
    line.swap(pending_);
    return true;
  }
  line.clear();
  if (impl_ && impl_->in_memory) {
    const std::string &t = impl_->text;
    if (impl_->at >= t.size()) return false;
    size_t end = t.find('\n', impl_->at);
    if (end == std::string::npos) end = t.size();
    line.assign(t, impl_->at, end - impl_->at);
    impl_->at = end + 1;
    while (!line.empty() && line.back() == '\r') line.pop_back();
    ++line_no_;
    return true;
  }
  if (!impl_ || !impl_->f) return false;
  bool any = false;
  for (;;) {
    if (impl_->pos == impl_->len) {
      const int n = gzread(impl_->f, impl_->chunk.data(), static_cast<unsigned>(impl_->chunk.size()));
      if (n < 0) impl_->failed = true;
      if (n <= 0) break;
      impl_->pos = 0;
      impl_->len = static_cast<size_t>(n);
    }
    const char *from = impl_->chunk.data() + impl_->pos;
    const size_t avail = impl_->len - impl_->pos;
    const void *nl = std::memchr(from, '\n', avail);
    const size_t take = nl ? static_cast<size_t>(static_cast<const char *>(nl) - from) + 1 : avail;
    line.append(from, take);
    impl_->pos += take;
    any = true;
    if (nl) break;
  }
  if (!any) {
    int err = Z_OK;
    gzerror(impl_->f, &err);
    if (err != Z_OK && err != Z_STREAM_END) impl_->failed = true;
    return false;
  }
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  ++line_no_;
  return true;
}

}  // namespace apvt
