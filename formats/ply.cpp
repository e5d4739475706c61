// SPDX-License-Identifier: MIT
// PLY reader and writer. See ply.h; format after Turk (1994) and Bourke's description of it.
//
// Method (read): the header (ply_header.h) gives every element's count and property types, checked
// against the bytes that follow it before anything is allocated. Positions (and per-vertex
// normals/UVs) go straight into pre-sized columns.
// ASCII body: runs of whole lines from the LineReader are cut into parts; since each line is one
// element, counting the newlines of the parts tells which element and index each part starts at,
// and the parts are parsed in parallel (TBB): vertices in place, faces into per-part buffers that
// are then appended in order. The first error by line number wins, so messages are deterministic.
// Binary body: read element by element through the LineReader's take(), byte-swapped as needed.
#include "ply.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "atomic_file.h"
#include "column_append.h"
#include "line_reader.h"
#include "ply_header.h"
#include "scratch_buffer.h"
#include "text_scan.h"

namespace qlod {

namespace {

using scan::describe;
using scan::skip_space;
using scan::skip_token;

using namespace ply;

// Where the body parser stands: element, index within it, and the file line (ASCII).
struct Cursor {
    size_t el = 0;
    uint64_t item = 0;
    uint64_t line = 0;
};

// Skips past elements that are complete (or empty).
void settle(const Header& h, Cursor& c) {
    while (c.el < h.elements.size() && c.item >= h.elements[c.el].count) {
        ++c.el;
        c.item = 0;
    }
}

void advance(const Header& h, Cursor& c, uint64_t lines) {
    c.line += lines;
    settle(h, c);
    while (lines > 0 && c.el < h.elements.size()) {
        uint64_t take = std::min(lines, h.elements[c.el].count - c.item);
        c.item += take;
        lines -= take;
        settle(h, c);
    }
}

// The soup columns the body writes to, shared by the ASCII parts and the binary reader.
struct Sink {
    Vec3f* pos = nullptr;
    Vec3f* nrm = nullptr;
    Vec2f* uv = nullptr;
    uint64_t nv = 0;
};

// Faces (and edges) parsed by one part of an ASCII block, appended in order afterwards.
struct PartOut {
    ScratchBuffer<uint32_t> sizes, corners, edges;
    ScratchBuffer<Vec2f> corner_uv;
    void clear() {
        sizes.clear();
        corners.clear();
        edges.clear();
        corner_uv.clear();
    }
};

struct Part {
    const char* b = nullptr;
    const char* e = nullptr;
    Cursor start;
    PartOut out;
    bool failed = false;
    std::string error;  // "LINE: problem"
};

class AsciiBody {
public:
    AsciiBody(const Header& h, const Sink& sink) : h_(h), sink_(sink) {}

    // Parses the lines of part p from its start cursor; stops at the first error.
    void parse(Part& part) const {
        Cursor c = part.start;
        std::vector<Vec2f> tc;
        for (const char* p = part.b; p < part.e;) {
            const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(part.e - p)));
            const char* le = nl ? nl : part.e;
            ++c.line;
            if (c.el >= h_.elements.size()) {
                const char* q = skip_space(p, le);
                if (q != le) {
                    fail(part, c, "unexpected " + describe(q, le) + " after the last element the header declares" +
                                      declared_counts());
                    return;
                }
            } else if (!element(p, le, h_.elements[c.el], c.item, c.line, part, tc)) {
                return;
            } else {
                ++c.item;
                settle(h_, c);
            }
            p = nl ? nl + 1 : part.e;
        }
    }

    std::string declared_counts() const {
        std::string s = " (";
        for (size_t i = 0; i < h_.elements.size(); ++i)
            s += (i ? ", " : "") + std::to_string(h_.elements[i].count) + " " + h_.elements[i].name;
        return s + ")";
    }

private:
    bool fail(Part& part, const Cursor& c, const std::string& what) const {
        part.failed = true;
        part.error = std::to_string(c.line) + ": " + what;
        return false;
    }

    bool element(const char* p, const char* e, const Element& el, uint64_t item, uint64_t line, Part& part,
                 std::vector<Vec2f>& tc) const {
        auto bad = [&](const std::string& what) {
            part.failed = true;
            part.error = std::to_string(line) + ": " + el.name + " " + std::to_string(item) + ": " + what;
            return false;
        };
        uint32_t face_size = 0;
        bool have_tc = false;
        tc.clear();
        for (const Property& pr : el.props) {
            p = skip_space(p, e);
            if (p == e) return bad("missing value for property '" + pr.name + "' (line ends early)");
            if (!pr.list()) {
                if (pr.role == Role::skip) {
                    p = skip_token(p, e);
                    continue;
                }
                if (pr.role == Role::edge_a || pr.role == Role::edge_b) {
                    uint64_t v;
                    const char* q = scan::parse_uint_token(p, e, v);
                    if (!q) return bad("expected a vertex index for '" + pr.name + "', found " + describe(p, e));
                    if (v >= sink_.nv) return bad("vertex index " + std::to_string(v) + " is out of range (" + std::to_string(sink_.nv) + " vertices)");
                    part.out.edges.push_back(uint32_t(v));
                    p = q;
                    continue;
                }
                float f;
                const char* q = scan::parse_float(p, e, f);
                if (!q) return bad("expected a number for property '" + pr.name + "', found " + describe(p, e));
                if (!std::isfinite(f)) return bad("property '" + pr.name + "' value " + describe(p, e) + " is not a finite number");
                p = q;
                switch (pr.role) {
                    case Role::x: sink_.pos[item].x = f; break;
                    case Role::y: sink_.pos[item].y = f; break;
                    case Role::z: sink_.pos[item].z = f; break;
                    case Role::nx: sink_.nrm[item].x = f; break;
                    case Role::ny: sink_.nrm[item].y = f; break;
                    case Role::nz: sink_.nrm[item].z = f; break;
                    case Role::u: sink_.uv[item].x = f; break;
                    case Role::v: sink_.uv[item].y = f; break;
                    default: break;
                }
                continue;
            }
            uint64_t n;
            const char* q = scan::parse_uint_token(p, e, n);
            if (!q) return bad("expected a list length for '" + pr.name + "', found " + describe(p, e));
            if (int64_t(n) > max_of(pr.count_type))
                return bad("list length " + std::to_string(n) + " does not fit its declared type " + type_name(pr.count_type));
            p = q;
            if (pr.role == Role::indices) {
                if (n < 3) return bad("face has " + std::to_string(n) + " vertices; at least 3 are needed");
                if (n > uint64_t(e - p) / 2 + 1)
                    return bad("face lists " + std::to_string(n) + " vertices but the line is too short to hold them");
                uint32_t* dst = part.out.corners.extend(n);
                for (uint64_t k = 0; k < n; ++k) {
                    p = skip_space(p, e);
                    uint64_t v;
                    q = scan::parse_digits(p, e, v);
                    if (!q || !scan::token_ends(q, e) || v >= sink_.nv) return bad(bad_index(p, e, n, k));
                    dst[k] = uint32_t(v);
                    p = q;
                }
                face_size = uint32_t(n);
            } else if (pr.role == Role::texcoord) {
                if (n % 2) return bad("texcoord list has an odd length " + std::to_string(n));
                for (uint64_t k = 0; k < n; k += 2) {
                    Vec2f t{0, 0};
                    for (uint64_t j = 0; j < 2; ++j) {
                        p = skip_space(p, e);
                        float f;
                        q = scan::parse_float(p, e, f);
                        if (!q) return bad("expected a texture coordinate, found " + describe(p, e));
                        if (!std::isfinite(f)) return bad("texture coordinate " + describe(p, e) + " is not a finite number");
                        (j ? t.y : t.x) = f;
                        p = q;
                    }
                    tc.push_back(t);
                }
                have_tc = true;
            } else {
                for (uint64_t k = 0; k < n; ++k) {
                    p = skip_space(p, e);
                    if (p == e) return bad("list '" + pr.name + "' holds fewer than " + std::to_string(n) + " values");
                    p = skip_token(p, e);
                }
            }
        }
        p = skip_space(p, e);
        if (p != e) return bad("unexpected " + describe(p, e) + " after the last property the header declares");
        if (el.kind == Kind::face) {
            part.out.sizes.push_back(face_size);
            if (h_.corner_uvs) {
                if (have_tc && tc.size() != face_size)
                    return bad("texcoord list has " + std::to_string(tc.size()) + " pairs for " + std::to_string(face_size) + " corners");
                for (uint32_t k = 0; k < face_size; ++k) part.out.corner_uv.push_back(have_tc ? tc[k] : Vec2f{0, 0});
            }
        }
        return true;
    }

    // Why the vertex index at p could not be taken.
    std::string bad_index(const char* p, const char* e, uint64_t n, uint64_t k) const {
        if (p == e) return "face lists " + std::to_string(n) + " vertices but the line holds only " + std::to_string(k);
        int64_t v;
        const char* q = scan::parse_int(p, e, v);
        if (!q || !scan::token_ends(q, e)) return "expected a vertex index, found " + describe(p, e);
        return "vertex index " + std::to_string(v) + " is out of range (" + std::to_string(sink_.nv) + " vertices)";
    }

    const Header& h_;
    Sink sink_;
};

// Appends faces, per-corner UVs and edges in file order.
class FaceSink {
public:
    explicit FaceSink(PolygonSoup& out) : out_(out), cvert_(out.corner_vert), cuv_(out.corner_uv), uvs_(out.uvs) {}

    bool add(const uint32_t* idx, uint32_t n, const Vec2f* uv) {
        if (cvert_.size() + n >= kInvalid) return false;
        cvert_.reserve_more(n);
        for (uint32_t k = 0; k < n; ++k) cvert_.push(idx[k]);
        if (uv) {
            for (uint32_t k = 0; k < n; ++k) {
                cuv_.push(uint32_t(uvs_.size()));
                uvs_.push(uv[k]);
            }
        }
        out_.face_start[++face_] = uint32_t(cvert_.size());
        return true;
    }
    void append(const PartOut& p) {
        if (!p.corner_uv.empty()) {
            size_t c = 0;
            for (size_t f = 0; f < p.sizes.size(); ++f) {
                add(p.corners.data() + c, p.sizes[f], p.corner_uv.data() + c);
                c += p.sizes[f];
            }
        } else if (!p.sizes.empty()) {  // the common case in bulk: corners copied, offsets summed
            const size_t base = cvert_.size();
            cvert_.reserve_more(p.corners.size());
            std::memcpy(cvert_.data() + base, p.corners.data(), p.corners.size() * sizeof(uint32_t));
            cvert_.advance(p.corners.size());
            uint32_t* fs = out_.face_start.data() + face_ + 1;
            uint32_t at = uint32_t(base);
            for (size_t f = 0; f < p.sizes.size(); ++f) fs[f] = at += p.sizes[f];
            face_ += p.sizes.size();
        }
        out_.feature_edges.insert(out_.feature_edges.end(), p.edges.data(), p.edges.data() + p.edges.size());
    }
    size_t corners() const { return cvert_.size(); }
    void finish() {
        cvert_.finish();
        cuv_.finish();
        uvs_.finish();
    }

private:
    PolygonSoup& out_;
    Appender<uint32_t> cvert_, cuv_;
    Appender<Vec2f> uvs_;
    size_t face_ = 0;
};

Status read_ascii_body(LineReader& in, const Header& h, const Sink& sink, FaceSink& faces) {
    AsciiBody body(h, sink);
    Cursor cur;
    cur.line = h.lines;
    settle(h, cur);
    const size_t threads = size_t(std::max(1, tbb::this_task_arena::max_concurrency()));
    std::vector<Part> parts;
    const char* b;
    const char* e;
    while (in.next_block(b, e)) {
        // Cut the block into parts at line ends, about 4 per thread and at least 256 KiB each.
        const size_t bytes = size_t(e - b);
        size_t want = std::max<size_t>(1, std::min(threads * 4, bytes / (256 << 10)));
        parts.resize(want);
        size_t n = 0;
        for (const char* p = b; p < e && n < want; ++n) {
            const char* q = n + 1 == want ? e : std::min(e, p + bytes / want);
            if (q < e) {
                const void* nl = std::memchr(q, '\n', size_t(e - q));
                q = nl ? static_cast<const char*>(nl) + 1 : e;
            }
            parts[n].b = p;
            parts[n].e = q;
            p = q;
        }
        parts.resize(n);
        for (size_t i = 0; i < n; ++i) {
            parts[i].start = cur;
            parts[i].failed = false;
            parts[i].out.clear();
            // Upper bounds (an index takes at least 2 bytes, a face line 8): no regrowth while parsing.
            const size_t bytes_i = size_t(parts[i].e - parts[i].b);
            if (h.nf > 0) {
                parts[i].out.corners.reserve(bytes_i / 2 + 16);
                parts[i].out.sizes.reserve(bytes_i / 8 + 16);
            }
            uint64_t lines = scan::count_newlines(parts[i].b, parts[i].e);
            if (parts[i].e > parts[i].b && parts[i].e[-1] != '\n') ++lines;  // the file's last line
            advance(h, cur, lines);
        }
        if (n == 1) body.parse(parts[0]);  // small input: no threads
        else tbb::parallel_for(size_t(0), n, [&](size_t i) { body.parse(parts[i]); });
        for (size_t i = 0; i < n; ++i) {
            if (parts[i].failed) return Status::bad_input(in.path() + ":" + parts[i].error);
            faces.append(parts[i].out);
            if (faces.corners() >= kInvalid) return Status::bad_input(in.path() + ": more than 4294967294 face corners");
        }
    }
    if (!in.status()) return in.status();
    if (cur.el < h.elements.size()) {
        const Element& el = h.elements[cur.el];
        return Status::bad_input(in.path() + ":" + std::to_string(cur.line + 1) + ": file ends after " +
                                 std::to_string(cur.item) + " of " + std::to_string(el.count) + " " + el.name +
                                 " elements the header declares");
    }
    return Status::ok();
}

class BinaryBody {
public:
    BinaryBody(LineReader& in, const Header& h, const Sink& sink, FaceSink& faces)
        : in_(in), h_(h), sink_(sink), faces_(faces), swap_(h.swap()) {}

    Status run() {
        for (const Element& el : h_.elements) {
            if (el.props.empty()) continue;
            for (uint64_t i = 0; i < el.count; ++i)
                if (!element(el, i)) return err_;
        }
        // Tolerate a trailing newline or padding of spaces; anything else means the counts lie.
        while (in_.remaining() > 0) {
            const uint64_t at = in_.offset();
            const size_t n = size_t(std::min<uint64_t>(in_.remaining(), 4096));
            const char* p = in_.take(n);
            if (!p) return in_.status() ? fail(at, "read failed") : in_.status();
            for (size_t k = 0; k < n; ++k)
                if (p[k] != '\n' && p[k] != '\r' && p[k] != ' ' && p[k] != '\0')
                    return fail(at + k, std::to_string(in_.remaining() + n - k) +
                                            " bytes of data after the last element the header declares");
        }
        return Status::ok();
    }

private:
    Status fail(uint64_t at, const std::string& what) {
        return Status::bad_input(in_.path() + ": byte " + std::to_string(at) + ": " + what);
    }

    bool cut_off(const Element& el, uint64_t i, uint64_t at) {
        if (!in_.status()) {
            err_ = in_.status();
            return false;
        }
        err_ = fail(at, el.name + " " + std::to_string(i) + " of " + std::to_string(el.count) +
                            " is cut off by the end of the file");
        return false;
    }

    bool element(const Element& el, uint64_t i) {
        const uint64_t at = in_.offset();
        auto bad = [&](const std::string& what) {
            err_ = fail(at, el.name + " " + std::to_string(i) + ": " + what);
            return false;
        };
        face_.clear();
        uv_.clear();
        bool have_tc = false;
        for (const Property& pr : el.props) {
            if (!pr.list()) {
                const char* p = in_.take(size_of(pr.type));
                if (!p) return cut_off(el, i, at);
                if (pr.role == Role::skip) continue;
                const double d = load(p, pr.type, swap_);
                if (pr.role == Role::edge_a || pr.role == Role::edge_b) {
                    if (d < 0 || d >= double(sink_.nv))
                        return bad("vertex index " + std::to_string(int64_t(d)) + " is out of range (" + std::to_string(sink_.nv) + " vertices)");
                    edge_[pr.role == Role::edge_b] = uint32_t(d);
                    continue;
                }
                const float f = float(d);
                if (!std::isfinite(f)) return bad("property '" + pr.name + "' is not a finite float (" + std::to_string(d) + ")");
                switch (pr.role) {
                    case Role::x: sink_.pos[i].x = f; break;
                    case Role::y: sink_.pos[i].y = f; break;
                    case Role::z: sink_.pos[i].z = f; break;
                    case Role::nx: sink_.nrm[i].x = f; break;
                    case Role::ny: sink_.nrm[i].y = f; break;
                    case Role::nz: sink_.nrm[i].z = f; break;
                    case Role::u: sink_.uv[i].x = f; break;
                    case Role::v: sink_.uv[i].y = f; break;
                    default: break;
                }
                continue;
            }
            const char* p = in_.take(size_of(pr.count_type));
            if (!p) return cut_off(el, i, at);
            const double dn = load(p, pr.count_type, swap_);
            if (dn < 0) return bad("list '" + pr.name + "' has a negative length " + std::to_string(int64_t(dn)));
            const uint64_t n = uint64_t(dn);
            const size_t item = size_of(pr.type);
            if (n > in_.remaining() / item)
                return bad("list '" + pr.name + "' of " + std::to_string(n) + " entries runs past the end of the file");
            if (pr.role == Role::indices && n < 3)
                return bad("face has " + std::to_string(n) + " vertices; at least 3 are needed");
            const char* q = in_.take(n * item);
            if (!q) return cut_off(el, i, at);
            if (pr.role == Role::indices) {
                for (uint64_t k = 0; k < n; ++k) {
                    const double v = load(q + k * item, pr.type, swap_);
                    if (v < 0 || v >= double(sink_.nv))
                        return bad("vertex index " + std::to_string(int64_t(v)) + " is out of range (" + std::to_string(sink_.nv) + " vertices)");
                    face_.push_back(uint32_t(v));
                }
            } else if (pr.role == Role::texcoord) {
                if (n % 2) return bad("texcoord list has an odd length " + std::to_string(n));
                for (uint64_t k = 0; k < n; k += 2) {
                    const float u = float(load(q + k * item, pr.type, swap_));
                    const float v = float(load(q + (k + 1) * item, pr.type, swap_));
                    if (!std::isfinite(u) || !std::isfinite(v)) return bad("texture coordinate is not a finite number");
                    uv_.push_back({u, v});
                }
                have_tc = true;
            }
        }
        if (el.kind == Kind::face) {
            const Vec2f* uv = nullptr;
            if (h_.corner_uvs) {
                if (have_tc && uv_.size() != face_.size())
                    return bad("texcoord list has " + std::to_string(uv_.size()) + " pairs for " + std::to_string(face_.size()) + " corners");
                if (!have_tc) uv_.assign(face_.size(), Vec2f{0, 0});
                uv = uv_.data();
            }
            if (!faces_.add(face_.data(), uint32_t(face_.size()), uv)) return bad("more than 4294967294 face corners");
        } else if (el.kind == Kind::edge) {
            edges.push_back(edge_[0]);
            edges.push_back(edge_[1]);
        }
        return true;
    }

public:
    std::vector<uint32_t> edges;  // feature edges read from the edge element

private:
    LineReader& in_;
    const Header& h_;
    Sink sink_;
    FaceSink& faces_;
    bool swap_;
    std::vector<uint32_t> face_;
    std::vector<Vec2f> uv_;
    uint32_t edge_[2] = {0, 0};
    Status err_;
};

// Fills corner_* from corner_vert when the attribute came per vertex.
void per_vertex_to_corners(const Column<uint32_t>& corner_vert, Column<uint32_t>& corner_attr) {
    corner_attr.resize(corner_vert.size());
    std::memcpy(corner_attr.data(), corner_vert.data(), corner_vert.size() * sizeof(uint32_t));
}

Status read_body(LineReader& in, const Header& h, PolygonSoup& out) {
    out.positions.resize(h.nv);
    if (h.vertex_normals) out.normals.resize(h.nv);
    if (h.vertex_uvs) out.uvs.resize(h.nv);
    if (h.nf > 0) {
        out.face_start.resize(h.nf + 1);
        out.face_start[0] = 0;
    }
    Sink sink{out.positions.data(), h.vertex_normals ? out.normals.data() : nullptr,
              h.vertex_uvs ? out.uvs.data() : nullptr, h.nv};
    FaceSink faces(out);
    Status st;
    if (h.format == Format::ascii) {
        st = read_ascii_body(in, h, sink, faces);
    } else {
        BinaryBody body(in, h, sink, faces);
        st = body.run();
        out.feature_edges.insert(out.feature_edges.end(), body.edges.begin(), body.edges.end());
    }
    faces.finish();
    if (!st) return st;
    if (h.vertex_normals) per_vertex_to_corners(out.corner_vert, out.corner_nrm);
    if (h.vertex_uvs) per_vertex_to_corners(out.corner_vert, out.corner_uv);
    return Status::ok();
}

// ---- writing ----

template <class T>
void put(std::string& b, T v) {
    char c[sizeof(T)];
    std::memcpy(c, &v, sizeof(T));
    if (kHostBigEndian) std::reverse(c, c + sizeof(T));
    b.append(c, sizeof(T));
}

// True when every vertex's corners agree on one value of the attribute; then per_vertex holds it.
template <class T>
bool one_per_vertex(const PolygonSoup& s, const Column<uint32_t>& corner_attr, const Column<T>& values,
                    std::vector<T>& per_vertex) {
    std::vector<uint32_t> first(s.num_vertices(), kInvalid);
    per_vertex.assign(s.num_vertices(), T{});
    for (size_t c = 0; c < s.num_corners(); ++c) {
        const uint32_t a = corner_attr[c];
        if (a == kInvalid) continue;
        const uint32_t v = s.corner_vert[c];
        if (first[v] == kInvalid) {
            first[v] = a;
            per_vertex[v] = values[a];
        } else if (first[v] != a && std::memcmp(&values[first[v]], &values[a], sizeof(T)) != 0) {
            return false;
        }
    }
    return true;
}

}  // namespace

Status read_ply(const std::string& path, PolygonSoup& out, const ReadSettings& settings) {
    out = PolygonSoup();
    LineReader in;
    Status st = in.open(path);
    if (!st) return st;
    in.on_progress(settings.progress);
    Header h;
    st = parse_header(in, h);
    if (st) st = read_body(in, h, out);
    if (!st) out = PolygonSoup();
    return st;
}

Status write_ply(const std::string& path, const PolygonSoup& soup) {
    Status st = check_soup(soup, path);
    if (!st) return st;
    const size_t nv = soup.num_vertices(), nf = soup.num_faces();
    std::vector<Vec3f> vnrm;
    std::vector<Vec2f> vuv;
    const bool has_nrm = !soup.corner_nrm.empty() && !soup.normals.empty();
    const bool has_uv = !soup.corner_uv.empty() && !soup.uvs.empty();
    if (has_nrm && !one_per_vertex(soup, soup.corner_nrm, soup.normals, vnrm)) {
        spdlog::warn("{}: normals differ between the corners of a vertex; PLY keeps one per vertex (averaged)", path);
        std::vector<Vec3d> sum(nv, Vec3d{0, 0, 0});
        for (size_t c = 0; c < soup.num_corners(); ++c)
            if (soup.corner_nrm[c] != kInvalid) sum[soup.corner_vert[c]] += to_d(soup.normals[soup.corner_nrm[c]]);
        for (size_t v = 0; v < nv; ++v) vnrm[v] = to_f(normalized(sum[v]));
    }
    const bool corner_uv = has_uv && !one_per_vertex(soup, soup.corner_uv, soup.uvs, vuv);
    uint32_t max_face = 0;
    for (size_t f = 0; f < nf; ++f) max_face = std::max(max_face, soup.face_size(f));
    const bool wide_count = max_face > 255 || (corner_uv && 2 * max_face > 255);
    const bool wide_index = nv > 2147483647u;

    std::string b;
    b += "ply\nformat binary_little_endian 1.0\ncomment written by qlod\n";
    b += "element vertex " + std::to_string(nv) + "\nproperty float x\nproperty float y\nproperty float z\n";
    if (has_nrm) b += "property float nx\nproperty float ny\nproperty float nz\n";
    if (has_uv && !corner_uv) b += "property float u\nproperty float v\n";
    const char* count_type = wide_count ? "uint" : "uchar";
    b += "element face " + std::to_string(nf) + "\nproperty list " + count_type + (wide_index ? " uint" : " int") +
         " vertex_indices\n";
    if (corner_uv) b += std::string("property list ") + count_type + " float texcoord\n";
    const size_t ne = soup.feature_edges.size() / 2;
    if (ne) b += "element edge " + std::to_string(ne) + "\nproperty int vertex1\nproperty int vertex2\n";
    b += "end_header\n";

    AtomicFile f;
    st = f.open(path);
    if (!st) return st;
    f.write(b);
    b.clear();
    auto flush_some = [&] {
        if (b.size() >= (1 << 16)) {
            f.write(b);
            b.clear();
        }
    };
    for (size_t v = 0; v < nv; ++v) {
        const Vec3f& p = soup.positions[v];
        put(b, p.x), put(b, p.y), put(b, p.z);
        if (has_nrm) put(b, vnrm[v].x), put(b, vnrm[v].y), put(b, vnrm[v].z);
        if (has_uv && !corner_uv) put(b, vuv[v].x), put(b, vuv[v].y);
        flush_some();
    }
    for (size_t fi = 0; fi < nf; ++fi) {
        const uint32_t n = soup.face_size(fi);
        if (wide_count) put(b, uint32_t(n));
        else put(b, uint8_t(n));
        for (uint32_t k = 0; k < n; ++k) put(b, soup.face(fi)[k]);
        if (corner_uv) {
            if (wide_count) put(b, uint32_t(2 * n));
            else put(b, uint8_t(2 * n));
            for (uint32_t k = 0; k < n; ++k) {
                const uint32_t a = soup.corner_uv[soup.face_start[fi] + k];
                const Vec2f t = a == kInvalid ? Vec2f{0, 0} : soup.uvs[a];
                put(b, t.x), put(b, t.y);
            }
        }
        flush_some();
    }
    for (size_t i = 0; i < ne; ++i) {
        put(b, uint32_t(soup.feature_edges[2 * i]));
        put(b, uint32_t(soup.feature_edges[2 * i + 1]));
        flush_some();
    }
    f.write(b);
    return f.commit();
}

}  // namespace qlod
