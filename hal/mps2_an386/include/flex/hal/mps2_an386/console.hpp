// The image's console without a C library: JSON lines built piecewise and written over
// semihosting (flushed as the small buffer fills), and the semihosting command line split into words.
#pragma once

#include <cstdint>
#include <type_traits>

#include "flex/hal/mps2_an386/semihosting.hpp"

namespace flex::hal::mps2 {

class Text {
 public:
  Text& operator<<(const char* s) {
    while (*s != '\0') put(*s++);
    return *this;
  }
  template <typename T>
    requires std::is_integral_v<T>
  Text& operator<<(T value) {
    std::uint32_t v = static_cast<std::uint32_t>(value);
    if constexpr (std::is_signed_v<T>) {
      if (value < 0) {
        put('-');
        v = 0u - v;
      }
    }
    char digits[11];
    int k = 0;
    do {
      digits[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (k > 0) put(digits[--k]);
    return *this;
  }
  // "key":value pairs after the first: `t.field("ticks", n)`.
  template <typename T>
  Text& field(const char* key, T value) {
    return *this << ",\"" << key << "\":" << value;
  }
  void flush() {
    buf_[n_] = '\0';
    if (n_ > 0) semihost_write0(buf_);
    n_ = 0;
  }

 private:
  void put(char c) {
    if (n_ == kSize - 1) flush();
    buf_[n_++] = c;
  }
  static constexpr int kSize = 128;
  char buf_[kSize];
  int n_ = 0;
};

inline bool equal(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) ++a, ++b;
  return *a == *b;
}

// Splits the command line in place: the first word is the image name; returns the word count.
inline int split(char* line, char** words, int max) {
  int count = 0;
  for (char* p = line; *p != '\0' && count < max;) {
    while (*p == ' ') *p++ = '\0';
    if (*p == '\0') break;
    words[count++] = p;
    while (*p != '\0' && *p != ' ') ++p;
  }
  return count;
}

// A path joined from two parts into buf (the vector's folder and a file name).
inline const char* join(char* buf, int size, const char* a, const char* b) {
  int n = 0;
  const char* const parts[] = {a, b};
  for (const char* s : parts) {
    while (*s != '\0' && n < size - 1) buf[n++] = *s++;
  }
  buf[n] = '\0';
  return buf;
}

}  // namespace flex::hal::mps2
