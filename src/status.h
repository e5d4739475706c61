// SPDX-License-Identifier: MIT
// Status: how bad input, I/O and encoder failures travel (STYLE.md rule 7). Misuse is an assert;
// nothing throws through the hot loops. The message is one line that names the file, the place
// (line or byte offset) and what is wrong, e.g. "mesh.obj:12: face index 0 is out of range".
#pragma once

#include <string>
#include <utility>

namespace qlod {

// Error classes; the command line maps each to its own exit code.
enum class ErrorKind : int {
    none = 0,
    usage = 2,      // bad command line or settings
    bad_input = 3,  // the input file is malformed
    io = 4,         // cannot read or write a file, disk full
    budget = 5,     // memory budget too small
    internal = 6,   // a bug: an invariant did not hold
    unreached = 7,  // a target level was not reached and --strict made that an error
};

class Status {
public:
    Status() = default;
    static Status ok() { return Status(); }
    static Status error(ErrorKind kind, std::string message) { return Status(kind, std::move(message)); }
    static Status bad_input(std::string message) { return Status(ErrorKind::bad_input, std::move(message)); }
    static Status io(std::string message) { return Status(ErrorKind::io, std::move(message)); }

    explicit operator bool() const { return kind_ == ErrorKind::none; }
    bool is_ok() const { return kind_ == ErrorKind::none; }
    ErrorKind kind() const { return kind_; }
    const std::string& message() const { return message_; }

private:
    Status(ErrorKind kind, std::string message) : kind_(kind), message_(std::move(message)) {}
    ErrorKind kind_ = ErrorKind::none;
    std::string message_;
};

}  // namespace qlod
