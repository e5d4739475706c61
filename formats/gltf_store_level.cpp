// SPDX-License-Identifier: MIT
// write_store_level(): a store's live quads as plain glTF accessor data in a scratch file (see
// gltf_store_level.h).
#include "gltf_store_level.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <vector>

#include "column.h"

namespace qlod {

namespace {

// Buffered sequential writer that flushes and drops what it wrote every kDropBytes.
class DropWriter {
public:
    static constexpr size_t kBuffer = size_t(1) << 20;
    static constexpr uint64_t kDropBytes = uint64_t(32) << 20;
    explicit DropWriter(int fd) : fd_(fd) { buf_.reserve(kBuffer); }
    void put(const void* p, size_t n) {
        const uint8_t* b = static_cast<const uint8_t*>(p);
        buf_.insert(buf_.end(), b, b + n);
        if (buf_.size() >= kBuffer) flush();
    }
    bool flush() {
        size_t at = 0;
        while (at < buf_.size() && err_ == 0) {
            const ssize_t w = ::write(fd_, buf_.data() + at, buf_.size() - at);
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) err_ = w < 0 ? errno : EIO;
            else at += size_t(w);
        }
        written_ += at;
        buf_.clear();
        if (err_ == 0 && written_ - dropped_ >= kDropBytes) {
            if (::fdatasync(fd_) != 0) err_ = errno;
            ::posix_fadvise(fd_, off_t(dropped_), off_t(written_ - dropped_), POSIX_FADV_DONTNEED);
            dropped_ = written_;
        }
        return err_ == 0;
    }
    uint64_t written() const { return written_ + buf_.size(); }
    int error() const { return err_; }

private:
    int fd_;
    std::vector<uint8_t> buf_;
    uint64_t written_ = 0, dropped_ = 0;
    int err_ = 0;
};

Vec3f sub(const Vec3f& a, const Vec3f& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
float dot(const Vec3f& a, const Vec3f& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

}  // namespace

Status write_store_level(const QuadStore& s, ScratchDir& scratch, const std::string& name,
                         const StoreLevelSettings& settings, GltfStreamedLevel& out) {
    out = GltfStreamedLevel{};
    const uint32_t nv = s.num_vertices(), nf = s.num_faces();
    Column<uint32_t> map;
    Column<Vec3f> nrm;
    if (Status st = make_scratch_column(map, scratch, name + ".map", nv); !st) return st;
    if (Status st = make_scratch_column(nrm, scratch, name + ".nrm", nv); !st) return st;
    // (1) used vertices (map = 1) and area-weighted normals.
    uint64_t quads = 0;
    for (uint32_t f = 0; f < nf; ++f) {
        if (s.face_dead(f)) continue;
        ++quads;
        const uint32_t* q = &s.he_vert[4 * f];
        const Vec3f d0 = sub(s.v_pos[q[2]], s.v_pos[q[0]]), d1 = sub(s.v_pos[q[3]], s.v_pos[q[1]]);
        const Vec3f n{d0.y * d1.z - d0.z * d1.y, d0.z * d1.x - d0.x * d1.z, d0.x * d1.y - d0.y * d1.x};
        for (int k = 0; k < 4; ++k) {
            map[q[k]] = 1;
            Vec3f& a = nrm[q[k]];
            a = {a.x + n.x, a.y + n.y, a.z + n.z};
        }
    }
    uint32_t used = 0;
    for (uint32_t v = 0; v < nv; ++v) map[v] = map[v] ? used++ : kInvalid;
    if (quads == 0) return Status::error(ErrorKind::usage, name + ": the level has no quads");

    const std::string path = scratch.file(name + ".glbin");
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) return scratch.write_error(errno, "level " + name);
    DropWriter w(fd);
    // (2) positions, then unit normals.
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < nv; ++v) {
        if (map[v] == kInvalid) continue;
        const Vec3f p = s.v_pos[v];
        const float c[3] = {p.x, p.y, p.z};
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
        w.put(&p, sizeof p);
    }
    out.normal_offset = w.written();
    for (uint32_t v = 0; v < nv; ++v) {
        if (map[v] == kInvalid) continue;
        Vec3f n = nrm[v];
        const float len = std::sqrt(dot(n, n));
        n = len > 0 ? Vec3f{n.x / len, n.y / len, n.z / len} : Vec3f{0, 0, 1};
        w.put(&n, sizeof n);
    }
    nrm = Column<Vec3f>();
    // (3) triangles.
    out.index_offset = w.written();
    out.index_type = used <= 65535 ? 5123 : 5125;
    uint32_t prev_first = kInvalid;
    for (uint32_t f = 0; f < nf; ++f) {
        if (s.face_dead(f)) continue;
        const uint32_t* q = &s.he_vert[4 * f];
        uint32_t k0 = 0;
        if (settings.keep_quads) {
            if (map[q[0]] == prev_first) k0 = 1;
        } else {
            if (splits_along_13(s.v_pos[q[0]], s.v_pos[q[1]], s.v_pos[q[2]], s.v_pos[q[3]])) k0 = 1;
        }
        const uint32_t a = map[q[k0]], b = map[q[(k0 + 1) & 3]], c = map[q[(k0 + 2) & 3]], d = map[q[(k0 + 3) & 3]];
        prev_first = a;
        const uint32_t t[6] = {a, b, c, a, c, d};
        if (out.index_type == 5123) {
            uint16_t t16[6];
            for (int k = 0; k < 6; ++k) t16[k] = uint16_t(t[k]);
            w.put(t16, sizeof t16);
        } else {
            w.put(t, sizeof t);
        }
    }
    w.flush();
    const int err = w.error() ? w.error() : (::close(fd) == 0 ? 0 : errno);
    if (w.error()) ::close(fd);
    if (err) return scratch.write_error(err, "level " + name);
    out.file = path;
    out.draco_file = scratch.file(name + ".drc");  // gltf_write.h: the Draco chunks, when asked for
    out.position_offset = 0;
    out.vertices = used;
    out.triangles = 2 * quads;
    out.quads = quads;
    for (int k = 0; k < 3; ++k) out.lo[k] = lo[k], out.hi[k] = hi[k];
    return Status::ok();
}

}  // namespace qlod
