// Writes a file so that it appears complete or not at all: the text goes to a temporary file
// next to the target, which commit() renames over the target. If commit() is never reached
// (an error, an exception), the destructor removes the temporary file. The file gets the mode
// the umask gives (0666 & ~umask), as a file opened by name would.
#pragma once

#include <fstream>
#include <string>

namespace flex::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::string target_path);  // throws InputError if it cannot be created
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  std::ostream& stream() { return out_; }
  void commit();  // flush, close, rename; throws InputError on a write error

 private:
  std::string target_;
  std::string temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace flex::io
