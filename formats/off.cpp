// SPDX-License-Identifier: MIT
// OFF reader. See off.h; format after Geomview's manual, section "OFF Files".
//
// Method: the header keyword tells which optional vertex fields follow (N: normal, C: colour,
// ST: texture coordinates) and whether the body is binary. The declared counts are checked
// against the bytes left in the file before the columns are sized, then the vertices and faces
// are read straight into them: ASCII line by line (comments stripped), binary through take().
#include "off.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>
#include <vector>

#include "column_append.h"
#include "line_reader.h"
#include "scratch_soup.h"
#include "text_scan.h"

namespace qlod {

namespace {

using scan::describe;
using scan::skip_space;
using scan::skip_token;

// "vertex 12" / "face 3" for messages, built only when one is needed.
struct Label {
    const char* kind;
    uint64_t index;
    std::string str() const { return std::string(kind) + " " + std::to_string(index); }
};

class OffReader {
public:
    OffReader(LineReader& in, PolygonSoup& out) : in_(in), out_(out) {}

    // The keyword and the counts, checked against the bytes that follow; in is left at the first vertex.
    Status header() {
        const char *p, *e;
        if (!content_line(p, e)) return in_.status() ? fail(in_.line_number(), "no OFF header (only comments)") : in_.status();
        if (!keyword(p, e)) return err_;
        if (h_.binary) return binary_counts() ? Status::ok() : err_;
        p = skip_space(p, e);
        if (p == e && !content_line(p, e)) return in_.status() ? fail(in_.line_number() + 1, "file ends before the vertex and face counts") : in_.status();
        return counts(p, e) ? Status::ok() : err_;
    }
    const OffHeader& declared() const { return h_; }

    Status run() {
        if (Status s = header(); !s) return s;
        allocate();
        if (h_.binary) return binary();
        const char *p, *e;
        if (!ascii_vertices() || !ascii_faces()) return err_;
        if (content_line(p, e))
            return fail(in_.line_number(), "unexpected " + describe(p, e) + " after the last face (the header declares " +
                                               std::to_string(h_.nv) + " vertices and " + std::to_string(h_.nf) + " faces)");
        if (!in_.status()) return in_.status();
        finish();
        return Status::ok();
    }

private:
    Status fail(uint64_t line, const std::string& what) {
        err_ = Status::bad_input(in_.path() + ":" + std::to_string(line) + ": " + what);
        return err_;
    }
    Status fail_at(uint64_t byte, const std::string& what) {
        err_ = Status::bad_input(in_.path() + ": byte " + std::to_string(byte) + ": " + what);
        return err_;
    }

    // The next line with something on it, '#' comments removed.
    bool content_line(const char*& p, const char*& e) {
        std::string_view line;
        while (in_.next_line(line)) {
            p = line.data();
            e = p + line.size();
            if (const void* hash = std::memchr(p, '#', line.size())) e = static_cast<const char*>(hash);
            p = skip_space(p, e);
            if (p != e) return true;
        }
        return false;
    }

    // [ST][C][N]OFF [BINARY]; without a keyword the line must be the counts. Leaves p after it.
    bool keyword(const char*& p, const char* e) {
        const char* t = skip_token(p, e);
        std::string_view k(p, size_t(t - p));
        if (!k.empty() && k.find_first_not_of("0123456789") == std::string_view::npos) return true;  // counts, no keyword
        const std::string_view full = k;
        if (k.substr(0, 2) == "ST") h_.st = true, k.remove_prefix(2);
        if (k.substr(0, 1) == "C") h_.color = true, k.remove_prefix(1);
        if (k.substr(0, 1) == "N") h_.normal = true, k.remove_prefix(1);
        if (k.substr(0, 1) == "4" || k.substr(0, 1) == "n") {
            fail(in_.line_number(), "'" + std::string(full) + "': only 3-dimensional OFF is supported");
            return false;
        }
        if (k != "OFF") {
            fail(in_.line_number(), "not an OFF file: expected the keyword OFF, found " + describe(p, e));
            return false;
        }
        p = skip_space(t, e);
        const char* t2 = skip_token(p, e);
        if (std::string_view(p, size_t(t2 - p)) == "BINARY") {
            h_.binary = true;
            p = skip_space(t2, e);
            if (p != e) {
                fail(in_.line_number(), "unexpected " + describe(p, e) + " after OFF BINARY");
                return false;
            }
        }
        return true;
    }

    bool counts(const char* p, const char* e) {
        uint64_t c[3] = {0, 0, 0};
        int n = 0;
        for (p = skip_space(p, e); p < e && n < 3; p = skip_space(p, e), ++n) {
            const char* q = scan::parse_uint_token(p, e, c[n]);
            if (!q) {
                fail(in_.line_number(), "expected the vertex, face and edge counts, found " + describe(p, e));
                return false;
            }
            p = q;
        }
        if (n < 2 || p != e) {
            fail(in_.line_number(), "expected the counts 'vertices faces [edges]', found " +
                                        std::to_string(n) + " number" + (n == 1 ? "" : "s") + (p != e ? " and more" : ""));
            return false;
        }
        h_.nv = c[0];
        h_.nf = c[1];
        return check_counts(in_.line_number(), 6, 8);
    }

    // Refuses counts the rest of the file cannot hold (vmin, fmin: least bytes per vertex, face).
    bool check_counts(uint64_t where, uint64_t vmin, uint64_t fmin) {
        const uint64_t avail = in_.remaining() + 1;
        if (h_.nv >= kInvalid || h_.nf >= kInvalid || h_.nv > avail / vmin || h_.nf > avail / fmin ||
            h_.nv * vmin + h_.nf * fmin > avail) {
            const std::string what = "the header declares " + std::to_string(h_.nv) + " vertices and " +
                                     std::to_string(h_.nf) + " faces but only " + std::to_string(in_.remaining()) +
                                     " bytes follow";
            if (h_.binary) fail_at(where, what);
            else fail(where, what);
            return false;
        }
        return true;
    }

    void allocate() {
        out_.positions.resize(h_.nv);
        if (h_.normal) out_.normals.resize(h_.nv);
        if (h_.st) out_.uvs.resize(h_.nv);
        if (h_.nf) {
            out_.face_start.resize(h_.nf + 1);
            out_.face_start[0] = 0;
        }
    }

    bool number(const char*& p, const char* e, float& v, const Label& what) {
        p = skip_space(p, e);
        const char* q = scan::parse_float(p, e, v);
        if (!q) {
            fail(in_.line_number(), what.str() + ": expected a number, found " + describe(p, e));
            return false;
        }
        if (!std::isfinite(v)) {
            fail(in_.line_number(), what.str() + ": value " + describe(p, e) + " is not a finite number");
            return false;
        }
        p = q;
        return true;
    }

    // Whatever follows the fields that are read must be numbers (colours, unused fields).
    bool only_numbers(const char* p, const char* e, const Label& what) {
        for (p = skip_space(p, e); p < e; p = skip_space(p, e)) {
            float ignored;
            if (!scan::parse_float(p, e, ignored)) {
                fail(in_.line_number(), what.str() + ": unexpected " + describe(p, e));
                return false;
            }
            p = skip_token(p, e);
        }
        return true;
    }

    bool ascii_vertices() {
        const char *p, *e;
        for (uint64_t i = 0; i < h_.nv; ++i) {
            if (!content_line(p, e)) {
                if (in_.status()) fail(in_.line_number() + 1, "file ends after " + std::to_string(i) + " of " + std::to_string(h_.nv) + " vertices");
                else err_ = in_.status();
                return false;
            }
            const Label what{"vertex", i};
            Vec3f& v = out_.positions[i];
            if (!number(p, e, v.x, what) || !number(p, e, v.y, what) || !number(p, e, v.z, what)) return false;
            if (h_.normal) {
                Vec3f& n = out_.normals[i];
                if (!number(p, e, n.x, what) || !number(p, e, n.y, what) || !number(p, e, n.z, what)) return false;
            }
            if (!only_numbers(p, e, what)) return false;
            if (h_.st) {  // the last two values of the line (colours before them may have 3 or 4 parts)
                const char* tokens[2] = {nullptr, nullptr};
                for (const char* q = skip_space(p, e); q < e; q = skip_space(skip_token(q, e), e)) {
                    tokens[0] = tokens[1];
                    tokens[1] = q;
                }
                if (!tokens[0]) {
                    fail(in_.line_number(), what.str() + ": missing texture coordinates s t");
                    return false;
                }
                const char* q = tokens[0];
                Vec2f& t = out_.uvs[i];
                if (!number(q, e, t.x, what) || !number(q, e, t.y, what)) return false;
            }
        }
        return true;
    }

    bool ascii_faces() {
        const char *p, *e;
        Appender<uint32_t> cvert(out_.corner_vert);
        for (uint64_t f = 0; f < h_.nf; ++f) {
            if (!content_line(p, e)) {
                if (in_.status()) fail(in_.line_number() + 1, "file ends after " + std::to_string(f) + " of " + std::to_string(h_.nf) + " faces");
                else err_ = in_.status();
                return false;
            }
            const Label what{"face", f};
            uint64_t n;
            const char* q = scan::parse_uint_token(p, e, n);
            if (!q) {
                fail(in_.line_number(), what.str() + ": expected the number of vertices, found " + describe(p, e));
                return false;
            }
            if (n < 3) {
                fail(in_.line_number(), what.str() + " has " + std::to_string(n) + " vertices; at least 3 are needed");
                return false;
            }
            p = q;
            for (uint64_t k = 0; k < n; ++k) {
                p = skip_space(p, e);
                int64_t v;
                q = scan::parse_int(p, e, v);
                if (!q || !scan::token_ends(q, e)) {
                    fail(in_.line_number(), p == e ? what.str() + " lists " + std::to_string(n) + " vertices but the line holds " + std::to_string(k)
                                                   : what.str() + ": expected a vertex index, found " + describe(p, e));
                    return false;
                }
                if (v < 0 || uint64_t(v) >= h_.nv) {
                    fail(in_.line_number(), what.str() + ": vertex index " + std::to_string(v) + " is out of range (" + std::to_string(h_.nv) + " vertices)");
                    return false;
                }
                cvert.push(uint32_t(v));
                p = q;
            }
            if (!only_numbers(p, e, what)) return false;
            if (cvert.size() >= kInvalid) {
                fail(in_.line_number(), "more than 4294967294 face corners");
                return false;
            }
            out_.face_start[f + 1] = uint32_t(cvert.size());
        }
        cvert.finish();
        return true;
    }

    // Big-endian 32-bit values of binary OFF.
    static uint32_t be32(const char* p) {
        unsigned char b[4];
        std::memcpy(b, p, 4);
        return uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | uint32_t(b[3]);
    }
    static float bef(const char* p) {
        uint32_t u = be32(p);
        float f;
        std::memcpy(&f, &u, 4);
        return f;
    }

    size_t binary_fields() const { return 3 + (h_.normal ? 3 : 0) + (h_.color ? 4 : 0) + (h_.st ? 2 : 0); }

    bool binary_counts() {
        const uint64_t at = in_.offset();
        const char* p = in_.take(12);
        if (!p) {
            if (in_.status()) fail_at(at, "file ends inside the binary counts");
            else err_ = in_.status();
            return false;
        }
        const int32_t nv = int32_t(be32(p)), nf = int32_t(be32(p + 4));
        if (nv < 0 || nf < 0) {
            fail_at(at, "negative vertex or face count");
            return false;
        }
        h_.nv = uint64_t(nv);
        h_.nf = uint64_t(nf);
        return check_counts(at, 4 * binary_fields(), 20);
    }

    Status binary() {
        const size_t fields = binary_fields();
        for (uint64_t i = 0; i < h_.nv; ++i) {
            const uint64_t vat = in_.offset();
            const char* q = in_.take(4 * fields);
            if (!q) return in_.status() ? fail_at(vat, "vertex " + std::to_string(i) + " of " + std::to_string(h_.nv) + " is cut off by the end of the file") : in_.status();
            float v[12];
            for (size_t k = 0; k < fields; ++k) v[k] = bef(q + 4 * k);
            for (size_t k = 0; k < 3 + (h_.normal ? 3u : 0u); ++k)
                if (!std::isfinite(v[k])) return fail_at(vat, "vertex " + std::to_string(i) + ": a coordinate is not a finite number");
            out_.positions[i] = {v[0], v[1], v[2]};
            if (h_.normal) out_.normals[i] = {v[3], v[4], v[5]};
            if (h_.st) out_.uvs[i] = {v[fields - 2], v[fields - 1]};
        }
        Appender<uint32_t> cvert(out_.corner_vert);
        for (uint64_t f = 0; f < h_.nf; ++f) {
            const uint64_t fat = in_.offset();
            const Label what{"face", f};
            auto cut = [&] {
                return in_.status() ? fail_at(fat, what.str() + " of " + std::to_string(h_.nf) + " is cut off by the end of the file") : in_.status();
            };
            const char* q = in_.take(4);
            if (!q) return cut();
            const int32_t n = int32_t(be32(q));
            if (n < 3) return fail_at(fat, what.str() + " has " + std::to_string(n) + " vertices; at least 3 are needed");
            if (uint64_t(n) * 4 + 4 > in_.remaining()) return cut();
            q = in_.take(size_t(n) * 4 + 4);
            if (!q) return cut();
            for (int32_t k = 0; k < n; ++k) {
                const int32_t v = int32_t(be32(q + 4 * k));
                if (v < 0 || uint64_t(v) >= h_.nv)
                    return fail_at(fat, what.str() + ": vertex index " + std::to_string(v) + " is out of range (" + std::to_string(h_.nv) + " vertices)");
                cvert.push(uint32_t(v));
            }
            const int32_t ncol = int32_t(be32(q + 4 * size_t(n)));
            if (ncol < 0 || ncol > 4) return fail_at(fat, what.str() + ": colour count " + std::to_string(ncol) + " (expected 0 to 4)");
            if (ncol > 0 && !in_.take(4 * size_t(ncol))) return cut();
            if (cvert.size() >= kInvalid) return fail_at(fat, "more than 4294967294 face corners");
            out_.face_start[f + 1] = uint32_t(cvert.size());
        }
        cvert.finish();
        while (in_.remaining() > 0) {
            const uint64_t tat = in_.offset();
            const char* q = in_.take(1);
            if (!q) return in_.status();
            if (*q != '\n' && *q != '\r' && *q != ' ' && *q != '\0')
                return fail_at(tat, std::to_string(in_.remaining() + 1) + " bytes of data after the last face the header declares");
        }
        finish();
        return Status::ok();
    }

    void finish() {
        auto copy = [&](Column<uint32_t>& dst) {
            dst.resize(out_.corner_vert.size());
            std::memcpy(dst.data(), out_.corner_vert.data(), out_.corner_vert.size() * sizeof(uint32_t));
        };
        if (h_.normal) copy(out_.corner_nrm);
        if (h_.st) copy(out_.corner_uv);
    }

    LineReader& in_;
    PolygonSoup& out_;
    OffHeader h_;
    Status err_;
};

}  // namespace

Status read_off_header(LineReader& in, OffHeader& h) {
    PolygonSoup unused;  // header() sizes nothing
    OffReader r(in, unused);
    const Status s = r.header();
    h = s ? r.declared() : OffHeader{};
    return s;
}

Status read_off(const std::string& path, PolygonSoup& out, const ReadSettings& settings) {
    out = PolygonSoup();
    LineReader in;
    Status st = in.open(path);
    if (!st) return st;
    in.on_progress(settings.progress);
    st = fill_soup(settings.scratch, settings.scratch_prefix, path, out, [&] { return OffReader(in, out).run(); });
    if (!st) out = PolygonSoup();
    return st;
}

}  // namespace qlod
