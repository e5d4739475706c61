// SPDX-License-Identifier: MIT
// FuzzFile: the readers take paths, so each fuzz input is written to a file in a private scratch
// directory (on /dev/shm when it exists, else $TMPDIR or /tmp), one directory per process so parallel
// fuzz jobs do not collide. The directory also holds "b.bin", 4 KiB (one quad's positions and indices,
// then a fixed pattern), so glTF inputs whose buffers[].uri is "b.bin" reach the external-buffer path.
// Removed at exit. check_read() holds what every reader target asserts after a read.

#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>

#include <fcntl.h>
#include <sys/stat.h>

#include "mesh_io.h"
#include "soup.h"
#include "status.h"

namespace qlod::fuzz {

class FuzzDir {
public:
    static FuzzDir& get() {
        static FuzzDir d;
        return d;
    }
    // Writes bytes to DIR/name (replacing it) and returns the path; aborts if the write fails, since
    // a fuzz run that cannot write its input tests nothing.
    std::string write(const std::string& name, const uint8_t* data, size_t size) {
        const std::string path = dir_ + "/" + name;
        int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
        if (fd < 0) std::abort();
        while (size > 0) {
            ssize_t n = ::write(fd, data, size);
            if (n <= 0) std::abort();
            data += n;
            size -= size_t(n);
        }
        ::close(fd);
        return path;
    }
    ~FuzzDir() {
        for (const char* n : {"in.obj", "in.ply", "in.off", "in.gltf", "in.glb", "b.bin"})
            ::unlink((dir_ + "/" + n).c_str());
        ::rmdir(dir_.c_str());
    }

private:
    FuzzDir() {
        const char* base = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : std::getenv("TMPDIR");
        dir_ = std::string(base ? base : "/tmp") + "/qlod-fuzz-" + std::to_string(::getpid());
        ::mkdir(dir_.c_str(), 0700);
        // One quad (4 float3 positions, then ushort indices 0 1 2 0 2 3), then bytes below 0x40, so
        // any float read from them is finite.
        uint8_t pattern[4096];
        const float quad[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
        const uint16_t index[6] = {0, 1, 2, 0, 2, 3};
        std::memcpy(pattern, quad, sizeof(quad));
        std::memcpy(pattern + sizeof(quad), index, sizeof(index));
        for (size_t i = sizeof(quad) + sizeof(index); i < sizeof(pattern); ++i) pattern[i] = uint8_t((i * 37 + (i >> 8)) & 0x3f);
        write("b.bin", pattern, sizeof(pattern));
    }
    std::string dir_;
};

// A soup that reads must be consistent (check_soup); a failure must leave it empty with a one-line
// message naming the file. Aborts otherwise (libFuzzer reports the input).
inline void check_read(const std::string& path, const Status& st, const PolygonSoup& soup) {
    if (st) {
        if (!check_soup(soup, path)) std::abort();
    } else {
        if (soup.num_vertices() != 0 || soup.num_faces() != 0) std::abort();
        if (st.message().rfind(path, 0) != 0 || st.message().find('\n') != std::string::npos) std::abort();
    }
}

}  // namespace qlod::fuzz
