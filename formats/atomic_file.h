// SPDX-License-Identifier: MIT
// AtomicFile: writes a file so that it appears whole or not at all. Writers never leave a half
// written mesh behind, and an error never destroys a file that was already at the path.
//
// Method: the bytes go to a temporary file created (O_EXCL) in the target's own directory
// (".NAME.PID.N.tmp", so the final rename stays within one file system), through a 1 MiB buffer.
// commit() flushes, fsyncs, renames the temporary over the target and fsyncs the directory. The
// destructor of an uncommitted AtomicFile removes the temporary. The first write error (ENOSPC,
// EFBIG, EIO) is kept and returned by commit() as Status::io naming the target path.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "status.h"

namespace qlod {

class AtomicFile {
public:
    static constexpr size_t kBufferBytes = size_t(1) << 20;

    AtomicFile() = default;
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    // Creates the temporary for path; io when the directory cannot take it.
    Status open(const std::string& path);
    // Buffered; after an error further writes are ignored and commit() reports the error.
    void write(const void* data, size_t n);
    void write(std::string_view s) { write(s.data(), s.size()); }
    // Makes the file appear at path. Without commit() the target is left as it was.
    Status commit();
    // Gives up: removes the temporary now (the destructor does the same).
    void discard();

    const std::string& path() const { return path_; }
    const std::string& temp_path() const { return temp_; }

private:
    bool flush();
    void fail(const char* what);

    std::string path_;
    std::string temp_;
    int fd_ = -1;
    std::string buf_;
    Status status_;
};

}  // namespace qlod
