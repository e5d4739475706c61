// SPDX-License-Identifier: MIT
// ScratchDir: a private scratch directory for out-of-core work (file-backed columns, sort runs),
// removed with everything in it when the object dies, when an error unwinds, and on SIGINT/SIGTERM.
//
// Method: create() makes a unique subdirectory of a parent with mkdtemp. Every file meant to live in
// it is named through file(name), which records its full path in a fixed, process-wide table of
// preallocated slots (no allocation, written before the slot is published with an atomic flag). The
// signal handler walks that table with unlink(2) and rmdir(2) only (async-signal-safe), then restores
// the default action and re-raises the signal, so the process still dies of it. The destructor removes
// the directory tree with std::filesystem (files that were not named through file() included).
// A process killed outright (SIGKILL, a crash, the machine going down) cannot clean up: each directory
// holds a ".lock" file under an exclusive flock(2) for the object's life, which the kernel drops when
// the process dies, so create() first removes the qlod-scratch-* directories of its parent whose lock
// it can take (their owner is gone) and whose lock file is older than a minute (not one being made).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "status.h"

namespace qlod {

class ScratchDir {
public:
    ScratchDir() = default;
    ~ScratchDir() { remove(); }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;

    // Makes PARENT/qlod-scratch-XXXXXX (parent "" means the current directory). io when the parent is
    // missing or not writable, naming it. Installs the SIGINT/SIGTERM cleanup handler where the
    // program has none (the action is SIG_DFL); a handler of the program's own is left in place.
    Status create(const std::string& parent);

    // Full path of NAME inside the directory, recorded for the signal-time cleanup.
    std::string file(const std::string& name);

    // Removes the directory and everything in it now (also done by the destructor).
    void remove();

    bool exists() const { return !path_.empty(); }
    const std::string& path() const { return path_; }

    // Why a write into the directory failed, as one line naming it: "DIR: no space left on device
    // (scratch directory) while writing WHAT" for ENOSPC/EDQUOT, the system's reason otherwise.
    Status write_error(int err, const std::string& what) const;

    // Gives a file named through file() all of its current length on disk now (posix_fallocate), so
    // that writes through a mapping cannot fail later with SIGBUS on a full disk.
    Status reserve_on_disk(const std::string& path, const std::string& what) const;

    // The default parent of a scratch directory for OUTPUT: the directory that holds it.
    static std::string default_parent(const std::string& output);

    // Removes the scratch directories in PARENT left by dead processes (see above) whose lock file is
    // at least min_age_seconds old; returns how many. create() calls it with 60.
    static int remove_stale(const std::string& parent, int min_age_seconds);

private:
    std::string path_;
    int lock_fd_ = -1;  // DIR/.lock, flock'ed exclusively while the directory lives
    int slot_base_ = -1;  // index of this directory's entry in the process-wide table
};

}  // namespace qlod

#include <cerrno>

#include "column.h"

namespace qlod {

// Creates column c as DIR/NAME.col holding count zeroed elements, its blocks reserved on disk at once:
// a full scratch disk is a Status naming the directory ("no space left"), never a SIGBUS later.
template <class T>
Status make_scratch_column(Column<T>& c, ScratchDir& dir, const std::string& name, size_t count) {
    const std::string path = dir.file(name + ".col");
    Status s = c.create_file(path, 0, name.c_str());
    if (!s) return s;
    // File columns allocate their blocks as they grow (column.h); the new elements are fresh zero pages.
    if (!c.try_resize(count))
        return dir.write_error(errno, "column " + name + " (" + std::to_string(uint64_t(count) * sizeof(T)) + " bytes)");
    return Status::ok();
}

}  // namespace qlod
