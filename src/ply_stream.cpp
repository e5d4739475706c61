// SPDX-License-Identifier: MIT
// Streaming PLY quads into file-backed columns. See ply_stream.h.
#include "ply_stream.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "line_reader.h"
#include "ply_header.h"
#include "progress_log.h"
#include "text_scan.h"

namespace qlod {

namespace {

using namespace ply;

// The shared header (ply_header.h), narrowed to what the stream keeps: positions and quad indices,
// vertices before faces, at least one face, 2^30 at most, and each face at least a quad's bytes. Normals,
// UVs (per vertex or per corner) and feature edges are not kept but are checked as the in-core reader
// checks them (finite floats, indices in range, a texcoord pair per corner), so that a file is accepted
// or refused the same way whatever the memory budget (found by fuzz_ply: a NaN UV passed out of core).
Status read_quad_header(LineReader& in, Header& h) {
    Status st = parse_header(in, h);
    if (!st) return st;
    auto bad = [&](uint64_t line, const std::string& what) {
        return Status::bad_input(in.path() + ":" + std::to_string(line) + ": " + what);
    };
    bool seen_vertex = false;
    long double need = 0;  // bytes the faces need at least, beyond parse_header's check
    for (Element& el : h.elements) {
        for (Property& p : el.props) {
            const bool keep = el.kind == Kind::vertex ? p.role != Role::skip && !p.list()
                              : el.kind == Kind::face ? p.role == Role::indices || p.role == Role::texcoord
                                                      : el.kind == Kind::edge;
            if (!keep) p.role = Role::skip;
            if (p.role == Role::indices && h.format != Format::ascii) need += (long double)el.count * 4 * size_of(p.type);
        }
        if (el.kind == Kind::vertex) seen_vertex = true;
        if (el.kind == Kind::face && !seen_vertex) return bad(el.line, "element face comes before element vertex");
    }
    if (h.nf == 0) return bad(h.lines, "the file holds no faces");
    if (h.nf >= (uint64_t(1) << 30)) return bad(h.lines, "more than 2^30 faces: too many for 32-bit half-edges");
    if (need > (long double)in.remaining())
        return bad(h.lines, "the header declares " + std::to_string(h.nf) + " quads, more than the " +
                                std::to_string(in.remaining()) + " bytes after it can hold");
    return Status::ok();
}

// Where decoded values go, with the bounding box grown as positions arrive.
struct Bounds {
    Vec3f lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    void grow(const Vec3f& p) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    void grow(const Bounds& o) {
        grow(o.lo);
        grow(o.hi);
    }
};

struct Sink {
    Vec3f* pos;
    uint32_t* quad;
    uint64_t nv;
    Bounds box;
};

const char* face_size_error(uint64_t n) {
    return n < 3 ? "face has fewer than 3 vertices"
                 : "face is not a quad; the out-of-core path needs quads (the in-core path splits other faces)";
}

// Fast paths for the common layouts: vertices of scalars only (fixed size, x y z at known offsets) and
// faces of one index list with a 1-byte count and 4-byte indices. False: take the general path.
// Which position axis a property fills (0, 1, 2), or -1: normals and UVs are checked as the in-core reader
// checks them (a value that is not a finite float is an error there too) and dropped.
int axis_of(Role r) { return r == Role::x ? 0 : r == Role::y ? 1 : r == Role::z ? 2 : -1; }

struct VertexLayout {
    size_t size = 0;
    size_t off[3] = {0, 0, 0};
    Type type[3] = {Type::none, Type::none, Type::none};
    struct Checked {
        size_t off;
        Type type;
        const std::string* name;
    };
    std::vector<Checked> checked;  // the other float properties read: normals, UVs
};

bool fixed_vertex(const Element& el, VertexLayout& lay) {
    if (el.kind != Kind::vertex) return false;
    lay = VertexLayout{};
    for (const Property& p : el.props) {
        if (p.list()) return false;
        if (p.role != Role::skip) {
            const int a = axis_of(p.role);
            if (a >= 0) {
                lay.off[a] = lay.size;
                lay.type[a] = p.type;
            } else {
                lay.checked.push_back({lay.size, p.type, &p.name});
            }
        }
        lay.size += size_of(p.type);
    }
    return true;
}

bool simple_face(const Element& el) {
    return el.kind == Kind::face && el.props.size() == 1 && size_of(el.props[0].count_type) == 1 && size_of(el.props[0].type) == 4;
}

// The fast paths decode whole chunks of fixed-size records (up to the reader's chunk) in parallel; the
// first bad record in file order is found by a min-reduction and reported as the one-by-one loop would.
constexpr uint64_t kNoError = ~uint64_t(0);
constexpr size_t kGrain = 16384;

struct Partial {
    Bounds box;
    uint64_t bad = kNoError;  // first record in the range that failed
    void join(const Partial& o) {
        box.grow(o.box);
        bad = std::min(bad, o.bad);
    }
};

// Face record j of a simple face element (1-byte count, four 4-byte indices): 0 when good, else 1 for a
// count other than 4 or 2 + k for index k out of range.
int decode_face(const char* rec, bool swap, bool is_signed, uint64_t nv, uint32_t out[4]) {
    if (uint8_t(rec[0]) != 4) return 1;
    std::memcpy(out, rec + 1, 16);
    for (int k = 0; k < 4; ++k) {
        if (swap) out[k] = __builtin_bswap32(out[k]);
        const int64_t val = is_signed ? int64_t(int32_t(out[k])) : int64_t(out[k]);
        if (val < 0 || uint64_t(val) >= nv) return 2 + k;
    }
    return 0;
}

Status read_binary(LineReader& in, const Header& h, Sink& sink, ProgressLog& progress) {
    const bool swap = h.swap();
    uint64_t vi = 0, fi = 0;
    for (const Element& el : h.elements) {
        VertexLayout lay;
        uint64_t i = 0;
        if (fixed_vertex(el, lay) && lay.size > 0) {
            const size_t vsize = lay.size;
            while (i < el.count) {
                const uint64_t m = std::min<uint64_t>(el.count - i, LineReader::kChunkBytes / vsize);
                const uint64_t at = in.offset();
                const char* q = in.take(size_t(m * vsize));
                if (!q) break;  // the general path below reports it
                Vec3f* out = sink.pos + vi;
                const Partial part = tbb::parallel_reduce(
                    tbb::blocked_range<uint64_t>(0, m, kGrain), Partial{},
                    [&](const tbb::blocked_range<uint64_t>& r, Partial b) {
                        for (uint64_t j = r.begin(); j < r.end(); ++j) {
                            const char* rec = q + j * vsize;
                            const Vec3f p{float(load(rec + lay.off[0], lay.type[0], swap)),
                                          float(load(rec + lay.off[1], lay.type[1], swap)),
                                          float(load(rec + lay.off[2], lay.type[2], swap))};
                            bool good = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
                            for (const auto& c : lay.checked) good = good && std::isfinite(float(load(rec + c.off, c.type, swap)));
                            if (!good) {
                                b.bad = std::min(b.bad, j);
                                break;
                            }
                            out[j] = p;
                            b.box.grow(p);
                        }
                        return b;
                    },
                    [](Partial a, const Partial& b) { a.join(b); return a; });
                if (part.bad != kNoError) {
                    // Name what failed: the position, else the first normal or UV that is not finite.
                    std::string what = "position is not finite";
                    const char* rec = q + part.bad * vsize;
                    bool pos_ok = true;
                    for (int a = 0; a < 3; ++a) pos_ok = pos_ok && std::isfinite(float(load(rec + lay.off[a], lay.type[a], swap)));
                    for (const auto& c : lay.checked)
                        if (pos_ok && !std::isfinite(float(load(rec + c.off, c.type, swap)))) {
                            what = "property '" + *c.name + "' is not a finite float";
                            break;
                        }
                    return Status::bad_input(in.path() + ": byte " + std::to_string(at + part.bad * vsize) + ": vertex " +
                                             std::to_string(i + part.bad) + ": " + what);
                }
                sink.box.grow(part.box);
                vi += m;
                i += m;
                progress.tick(in.offset());
            }
        } else if (simple_face(el)) {
            const bool is_signed = el.props[0].type == Type::i32;
            constexpr size_t kRec = 17;
            while (i < el.count) {
                const uint64_t m = std::min<uint64_t>(el.count - i, LineReader::kChunkBytes / kRec);
                const uint64_t at = in.offset();
                const char* q = in.take(size_t(m * kRec));
                if (!q) break;  // the general path below reports it
                uint32_t* out = sink.quad + 4 * fi;
                const uint64_t bad = tbb::parallel_reduce(
                    tbb::blocked_range<uint64_t>(0, m, kGrain), kNoError,
                    [&](const tbb::blocked_range<uint64_t>& r, uint64_t b) {
                        for (uint64_t j = r.begin(); j < r.end(); ++j)
                            if (decode_face(q + j * kRec, swap, is_signed, sink.nv, out + 4 * j) != 0) return std::min(b, j);
                        return b;
                    },
                    [](uint64_t a, uint64_t b) { return std::min(a, b); });
                if (bad != kNoError) {
                    uint32_t v[4];
                    const int e = decode_face(q + bad * kRec, swap, is_signed, sink.nv, v);
                    const std::string where =
                        in.path() + ": byte " + std::to_string(at + bad * kRec) + ": face " + std::to_string(i + bad) + ": ";
                    if (e == 1) return Status::bad_input(where + face_size_error(uint8_t(q[bad * kRec])));
                    const int64_t val = is_signed ? int64_t(int32_t(v[e - 2])) : int64_t(v[e - 2]);
                    return Status::bad_input(where + "vertex index " + std::to_string(val) + " is out of range (" +
                                             std::to_string(sink.nv) + " vertices)");
                }
                fi += m;
                i += m;
                progress.tick(in.offset());
            }
        }
        for (; i < el.count; ++i) {
            const uint64_t at = in.offset();
            auto bad = [&](const std::string& what) {
                return Status::bad_input(in.path() + ": byte " + std::to_string(at) + ": " + el.name + " " +
                                         std::to_string(i) + ": " + what);
            };
            auto cut = [&]() {
                if (!in.status()) return in.status();
                return bad("cut off by the end of the file");
            };
            Vec3f p{0, 0, 0};
            for (const Property& pr : el.props) {
                if (!pr.list()) {
                    const char* q = in.take(size_of(pr.type));
                    if (!q) return cut();
                    if (pr.role == Role::skip) continue;
                    const double d = load(q, pr.type, swap);
                    if (pr.role == Role::edge_a || pr.role == Role::edge_b) {  // checked as the in-core reader does
                        if (d < 0 || d >= double(sink.nv))
                            return bad("vertex index " + std::to_string(int64_t(d)) + " is out of range (" +
                                       std::to_string(sink.nv) + " vertices)");
                        continue;
                    }
                    const float f = float(d);
                    if (!std::isfinite(f)) return bad("property '" + pr.name + "' is not a finite float");
                    if (const int a = axis_of(pr.role); a >= 0) (a == 0 ? p.x : a == 1 ? p.y : p.z) = f;
                    continue;
                }
                const char* c = in.take(size_of(pr.count_type));
                if (!c) return cut();
                const double dn = load(c, pr.count_type, swap);
                if (dn < 0) return bad("list '" + pr.name + "' has a negative length");
                const uint64_t n = uint64_t(dn);
                const size_t item = size_of(pr.type);
                if (pr.role == Role::indices && n != 4) return bad(face_size_error(n));
                if (n > in.remaining() / item) return bad("list '" + pr.name + "' runs past the end of the file");
                const char* q = in.take(n * item);
                if (!q) return cut();
                if (pr.role == Role::texcoord) {
                    if (n % 2) return bad("texcoord list has an odd length " + std::to_string(n));
                    for (uint64_t k = 0; k < n; ++k)
                        if (!std::isfinite(float(load(q + k * item, pr.type, swap))))
                            return bad("texture coordinate is not a finite number");
                    if (n != 8) return bad("texcoord list has " + std::to_string(n / 2) + " pairs for 4 corners");
                    continue;
                }
                if (pr.role != Role::indices) continue;
                for (int k = 0; k < 4; ++k) {
                    const double v = load(q + k * item, pr.type, swap);
                    if (v < 0 || v >= double(sink.nv))
                        return bad("vertex index " + std::to_string(int64_t(v)) + " is out of range (" +
                                   std::to_string(sink.nv) + " vertices)");
                    sink.quad[4 * fi + k] = uint32_t(v);
                }
            }
            if (el.kind == Kind::vertex) {
                sink.pos[vi++] = p;
                sink.box.grow(p);
            } else if (el.kind == Kind::face) {
                ++fi;
            }
            progress.tick(in.offset());
        }
    }
    while (in.remaining() > 0) {  // tolerate trailing newlines or spaces only
        const uint64_t at = in.offset();
        const size_t n = size_t(std::min<uint64_t>(in.remaining(), 4096));
        const char* q = in.take(n);
        if (!q) return in.status() ? Status::io(in.path() + ": read failed") : in.status();
        for (size_t k = 0; k < n; ++k)
            if (q[k] != '\n' && q[k] != '\r' && q[k] != ' ' && q[k] != '\0')
                return Status::bad_input(in.path() + ": byte " + std::to_string(at + k) +
                                         ": data after the last element the header declares");
    }
    return Status::ok();
}

Status read_ascii(LineReader& in, const Header& h, Sink& sink, ProgressLog& progress) {
    uint64_t vi = 0, fi = 0;
    std::string_view line;
    for (const Element& el : h.elements) {
        for (uint64_t i = 0; i < el.count; ++i) {
            if (!in.next_line(line)) {
                if (!in.status()) return in.status();
                return Status::bad_input(in.path() + ":" + std::to_string(in.line_number() + 1) + ": file ends after " +
                                         std::to_string(i) + " of " + std::to_string(el.count) + " " + el.name +
                                         " elements the header declares");
            }
            auto bad = [&](const std::string& what) {
                return Status::bad_input(in.path() + ":" + std::to_string(in.line_number()) + ": " + el.name + " " +
                                         std::to_string(i) + ": " + what);
            };
            const char* p = line.data();
            const char* e = p + line.size();
            Vec3f pos{0, 0, 0};
            for (const Property& pr : el.props) {
                p = scan::skip_space(p, e);
                if (p == e) return bad("line ends before property '" + pr.name + "'");
                if (!pr.list()) {
                    if (pr.role == Role::skip) {
                        p = scan::skip_token(p, e);
                        continue;
                    }
                    if (pr.role == Role::edge_a || pr.role == Role::edge_b) {  // checked as the in-core reader does
                        uint64_t v;
                        const char* q = scan::parse_uint_token(p, e, v);
                        if (!q) return bad("expected a vertex index for '" + pr.name + "', found " + scan::describe(p, e));
                        if (v >= sink.nv)
                            return bad("vertex index " + std::to_string(v) + " is out of range (" + std::to_string(sink.nv) +
                                       " vertices)");
                        p = q;
                        continue;
                    }
                    float f;
                    const char* q = scan::parse_float(p, e, f);
                    if (!q || !std::isfinite(f))
                        return bad("expected a finite number for '" + pr.name + "', found " + scan::describe(p, e));
                    if (const int a = axis_of(pr.role); a >= 0) (a == 0 ? pos.x : a == 1 ? pos.y : pos.z) = f;
                    p = q;
                    continue;
                }
                uint64_t n;
                const char* q = scan::parse_uint_token(p, e, n);
                if (!q) return bad("expected a list length, found " + scan::describe(p, e));
                if (int64_t(n) > max_of(pr.count_type))
                    return bad("list length " + std::to_string(n) + " does not fit its declared type " + type_name(pr.count_type));
                p = q;
                if (pr.role == Role::indices && n != 4) return bad(face_size_error(n));
                if (pr.role == Role::texcoord && n % 2) return bad("texcoord list has an odd length " + std::to_string(n));
                if (pr.role == Role::texcoord && n != 8) return bad("texcoord list has " + std::to_string(n / 2) + " pairs for 4 corners");
                for (uint64_t k = 0; k < n; ++k) {
                    p = scan::skip_space(p, e);
                    if (p == e) return bad("list '" + pr.name + "' holds fewer than " + std::to_string(n) + " values");
                    if (pr.role == Role::texcoord) {
                        float f;
                        q = scan::parse_float(p, e, f);
                        if (!q || !std::isfinite(f)) return bad("texture coordinate " + scan::describe(p, e) + " is not a finite number");
                        p = q;
                        continue;
                    }
                    if (pr.role != Role::indices) {
                        p = scan::skip_token(p, e);
                        continue;
                    }
                    int64_t v;
                    q = scan::parse_int(p, e, v);
                    if (!q || !scan::token_ends(q, e))
                        return bad("expected a vertex index, found " + scan::describe(p, e));
                    if (v < 0 || uint64_t(v) >= sink.nv)
                        return bad("vertex index " + std::to_string(v) + " is out of range (" + std::to_string(sink.nv) +
                                   " vertices)");
                    sink.quad[4 * fi + k] = uint32_t(v);
                    p = q;
                }
            }
            p = scan::skip_space(p, e);
            if (p != e) return bad("unexpected " + scan::describe(p, e) + " after the last property");
            if (el.kind == Kind::vertex) {
                sink.pos[vi++] = pos;
                sink.box.grow(pos);
            } else if (el.kind == Kind::face) {
                ++fi;
            }
            progress.tick(in.offset());
        }
    }
    while (in.next_line(line)) {
        const char* p = scan::skip_space(line.data(), line.data() + line.size());
        if (p != line.data() + line.size())
            return Status::bad_input(in.path() + ":" + std::to_string(in.line_number()) +
                                     ": data after the last element the header declares");
    }
    return in.status();
}

}  // namespace

Status stream_read_ply_quads(const std::string& path, ScratchDir& dir, StreamedQuads& out) {
    LineReader in;
    Status st = in.open(path);
    if (!st) return st;
    Header h;
    st = read_quad_header(in, h);
    if (!st) return st;
    st = make_scratch_column(out.positions, dir, "in.pos", size_t(h.nv));
    if (st) st = make_scratch_column(out.quads, dir, "in.quad", size_t(4 * h.nf));
    if (!st) return st;
    Sink sink{out.positions.data(), out.quads.data(), h.nv, {}};
    ProgressLog progress("read " + path + " (bytes)", in.file_size());
    st = h.format == Format::ascii ? read_ascii(in, h, sink, progress) : read_binary(in, h, sink, progress);
    if (!st) return st;
    out.lo = h.nv ? sink.box.lo : Vec3f{0, 0, 0};
    out.hi = h.nv ? sink.box.hi : Vec3f{0, 0, 0};
    out.bytes_read = in.file_size();
    return Status::ok();
}

}  // namespace qlod
