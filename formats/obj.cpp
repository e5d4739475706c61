// SPDX-License-Identifier: MIT
// OBJ reader and writer. See obj.h; statements after the Wavefront "Object Files (.obj)" spec,
// Appendix B1 of the Advanced Visualizer manual (polygonal part only).
//
// Method (read): one pass over the lines of a LineReader (fixed buffer); each statement is parsed
// in place into the soup's columns through Appenders. Negative indices are resolved against the
// count so far. Positive indices may point forward (some exporters write faces first), so they are
// checked at the end against the final counts, naming the line of the largest one. The per-corner
// uv and normal columns are started (and back-filled with kInvalid) at the first corner that has one.
// Method (write): v, vt, vn, then the faces with usemtl where the material changes, then `l` pairs.
#include "obj.h"

#include <charconv>
#include <cstring>
#include <filesystem>
#include <cmath>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "atomic_file.h"
#include "column_append.h"
#include "line_reader.h"
#include "scratch_soup.h"
#include "text_scan.h"

namespace qlod {

namespace {

using scan::describe;
using scan::skip_space;
using scan::skip_token;

// The largest positive index of one kind seen so far and the line it was on.
struct ForwardRef {
    uint64_t index = 0;
    uint64_t line = 0;
};

bool is_skipped_statement(std::string_view k) {
    static const char* const kSkipped[] = {"g",    "o",    "s",        "mg",       "p",          "vp",        "cstype",
                                           "deg",  "bmat", "step",     "curv",     "curv2",      "surf",      "parm",
                                           "trim", "hole", "scrv",     "sp",       "end",        "con",       "bevel",
                                           "lod",  "call", "c_interp", "d_interp", "shadow_obj", "trace_obj", "ctech",
                                           "stech", "csh", "maplib",   "usemap"};
    for (const char* s : kSkipped)
        if (k == s) return true;
    return false;
}

class ObjReader {
public:
    ObjReader(LineReader& in, PolygonSoup& out)
        : in_(in),
          out_(out),
          pos_(out.positions),
          uv_(out.uvs),
          nrm_(out.normals),
          fstart_(out.face_start),
          cvert_(out.corner_vert),
          cuv_(out.corner_uv),
          cnrm_(out.corner_nrm),
          fmat_(out.face_material) {}

    Status run() {
        std::string_view line;
        while (in_.next_line(line)) {
            const char* p = skip_space(line.data(), line.data() + line.size());
            const char* e = line.data() + line.size();
            if (p == e || *p == '#') continue;
            if (!statement(p, e)) return err_;
        }
        if (!in_.status()) return in_.status();
        if (!check_forward(fwd_v_, pos_.size(), "vertex") || !check_forward(fwd_vt_, uv_.size(), "texture") ||
            !check_forward(fwd_vn_, nrm_.size(), "normal"))
            return err_;
        finish();
        return Status::ok();
    }

private:
    bool fail(const std::string& what, uint64_t line = 0) {
        err_ = Status::bad_input(in_.path() + ":" + std::to_string(line ? line : in_.line_number()) + ": " + what);
        return false;
    }

    bool statement(const char* p, const char* e) {
        const char* t = skip_token(p, e);
        const std::string_view k(p, size_t(t - p));
        const char* rest = skip_space(t, e);
        if (k == "v") return vertex(rest, e);
        if (k == "f" || k == "fo") return face(rest, e);
        if (k == "vt") return texcoord(rest, e);
        if (k == "vn") return normal(rest, e);
        if (k == "l") return polyline(rest, e);
        if (k == "usemtl") return usemtl(rest, e);
        if (k == "mtllib") {
            out_.material_library = trimmed(rest, e);
            return true;
        }
        if (is_skipped_statement(k)) return true;
        return fail("unknown statement " + describe(p, e) + " (is this an OBJ file?)");
    }

    static std::string trimmed(const char* p, const char* e) {
        while (e > p && scan::is_space(e[-1])) --e;
        return std::string(p, size_t(e - p));
    }

    // Reads n floats of a v/vt/vn statement; false with a message when one is missing or bad.
    bool floats(const char*& p, const char* e, float* v, int n, const char* what) {
        for (int i = 0; i < n; ++i) {
            p = skip_space(p, e);
            const char* q = scan::parse_float(p, e, v[i]);
            if (!q) return fail(std::string(what) + ": expected a number, found " + describe(p, e));
            if (!std::isfinite(v[i])) return fail(std::string(what) + ": value " + describe(p, e) + " is not a finite number");
            p = q;
        }
        return true;
    }

    // Optional trailing numbers (at most max_extra of them), then the end of the line.
    bool trailing(const char* p, const char* e, int max_extra, const char* what) {
        for (int i = 0;; ++i) {
            p = skip_space(p, e);
            if (p == e || *p == '#') return true;
            float ignored;
            if (i == max_extra || !scan::parse_float(p, e, ignored))
                return fail(std::string(what) + ": unexpected " + describe(p, e));
            p = skip_token(p, e);
        }
    }

    bool vertex(const char* p, const char* e) {
        Vec3f v;
        if (!floats(p, e, &v.x, 3, "vertex")) return false;
        if (pos_.size() >= kInvalid - 1) return fail("more than 4294967294 vertices");
        pos_.push(v);
        return trailing(p, e, 4, "vertex");  // w, or a colour r g b [a]
    }

    bool texcoord(const char* p, const char* e) {
        Vec2f t{0, 0};
        if (!floats(p, e, &t.x, 1, "texture coordinate")) return false;
        p = skip_space(p, e);
        if (p != e && *p != '#' && !floats(p, e, &t.y, 1, "texture coordinate")) return false;
        uv_.push(t);
        return trailing(p, e, 1, "texture coordinate");  // w
    }

    bool normal(const char* p, const char* e) {
        Vec3f n;
        if (!floats(p, e, &n.x, 3, "normal")) return false;
        nrm_.push(n);
        return trailing(p, e, 0, "normal");
    }

    // Turns the OBJ index i (1-based, or negative: relative to the end) into a 0-based one.
    bool resolve(int64_t i, size_t count, ForwardRef& fwd, const char* kind, uint32_t& idx) {
        if (i > 0) {
            if (uint64_t(i) >= kInvalid) return fail(std::string(kind) + " index " + std::to_string(i) + " is too large");
            if (uint64_t(i) > count && uint64_t(i) > fwd.index) fwd = {uint64_t(i), in_.line_number()};
            idx = uint32_t(i - 1);
            return true;
        }
        if (i == 0) return fail(std::string(kind) + " index 0 is invalid (OBJ indices start at 1)");
        if (uint64_t(-i) > count)
            return fail("relative " + std::string(kind) + " index " + std::to_string(i) + " points before the first " + kind +
                        " (" + std::to_string(count) + " so far)");
        idx = uint32_t(int64_t(count) + i);
        return true;
    }

    bool check_forward(const ForwardRef& fwd, size_t count, const char* kind) {
        if (fwd.index <= count) return true;
        const std::string what = std::string(kind) == "vertex" ? (count == 1 ? "vertex" : "vertices")
                                                               : std::string(kind) + (count == 1 ? "" : "s");
        return fail(std::string(kind) + " index " + std::to_string(fwd.index) + " is out of range (the file has " +
                        std::to_string(count) + " " + what + ")",
                    fwd.line);
    }

    // One corner "v", "v/vt", "v//vn" or "v/vt/vn" at p; has_vt, has_vn say which were there.
    bool corner(const char*& p, const char* e, int64_t& v, int64_t& vt, int64_t& vn, bool& has_vt, bool& has_vn,
                const char* what) {
        const char* s = p;
        const char* q = scan::parse_int(p, e, v);
        has_vt = has_vn = false;
        if (q && q < e && *q == '/') {
            ++q;
            if (q < e && *q != '/') {
                q = scan::parse_int(q, e, vt);
                has_vt = true;
            }
            if (q && q < e && *q == '/') {
                q = scan::parse_int(q + 1, e, vn);
                has_vn = true;
            }
        }
        if (!q || !scan::token_ends(q, e)) return fail(std::string(what) + ": malformed vertex reference " + describe(s, e));
        p = q;
        return true;
    }

    bool face(const char* p, const char* e) {
        if (fstart_.size() == 0) fstart_.push(0);
        uint32_t n = 0;
        for (p = skip_space(p, e); p < e; p = skip_space(p, e)) {
            if (*p == '#') break;
            int64_t v = 0, vt = 0, vn = 0;
            bool has_vt, has_vn;
            uint32_t iv, it = kInvalid, in = kInvalid;
            if (!corner(p, e, v, vt, vn, has_vt, has_vn, "face")) return false;
            if (!resolve(v, pos_.size(), fwd_v_, "vertex", iv)) return false;
            if (has_vt && !resolve(vt, uv_.size(), fwd_vt_, "texture", it)) return false;
            if (has_vn && !resolve(vn, nrm_.size(), fwd_vn_, "normal", in)) return false;
            cvert_.push(iv);
            if (has_vt && !use_uv_) {
                while (cuv_.size() + 1 < cvert_.size()) cuv_.push(kInvalid);
                use_uv_ = true;
            }
            if (use_uv_) cuv_.push(it);
            if (has_vn && !use_nrm_) {
                while (cnrm_.size() + 1 < cvert_.size()) cnrm_.push(kInvalid);
                use_nrm_ = true;
            }
            if (use_nrm_) cnrm_.push(in);
            ++n;
        }
        if (n < 3)
            return fail("face has " + std::to_string(n) + (n == 1 ? " vertex" : " vertices") + "; at least 3 are needed");
        if (cvert_.size() >= kInvalid) return fail("more than 4294967294 face corners");
        fstart_.push(uint32_t(cvert_.size()));
        if (use_mat_) fmat_.push(material_);
        return true;
    }

    bool polyline(const char* p, const char* e) {
        line_verts_.clear();
        for (p = skip_space(p, e); p < e; p = skip_space(p, e)) {
            if (*p == '#') break;
            int64_t v = 0, vt = 0, vn = 0;
            bool has_vt, has_vn;
            uint32_t iv;
            if (!corner(p, e, v, vt, vn, has_vt, has_vn, "line")) return false;
            if (has_vn) return fail("line: normal index in a line statement");
            if (!resolve(v, pos_.size(), fwd_v_, "vertex", iv)) return false;
            line_verts_.push_back(iv);
        }
        if (line_verts_.size() < 2)
            return fail("line has " + std::to_string(line_verts_.size()) + (line_verts_.size() == 1 ? " vertex" : " vertices") +
                        "; at least 2 are needed");
        for (size_t i = 0; i + 1 < line_verts_.size(); ++i) {
            out_.feature_edges.push_back(line_verts_[i]);
            out_.feature_edges.push_back(line_verts_[i + 1]);
        }
        return true;
    }

    bool usemtl(const char* p, const char* e) {
        std::string name = trimmed(p, e);
        if (name.empty()) return fail("usemtl without a material name");
        if (!use_mat_) {
            use_mat_ = true;
            const size_t faces = fstart_.size() ? fstart_.size() - 1 : 0;
            if (faces > 0) {
                material_index_["default"] = 0;
                out_.materials.push_back("default");
                for (size_t f = 0; f < faces; ++f) fmat_.push(0);
            }
        }
        auto it = material_index_.find(name);
        if (it == material_index_.end()) {
            if (out_.materials.size() >= 65535) return fail("more than 65535 materials");
            it = material_index_.emplace(name, uint16_t(out_.materials.size())).first;
            out_.materials.push_back(name);
        }
        material_ = it->second;
        return true;
    }

    void finish() {
        if (use_uv_)
            while (cuv_.size() < cvert_.size()) cuv_.push(kInvalid);
        if (use_nrm_)
            while (cnrm_.size() < cvert_.size()) cnrm_.push(kInvalid);
        pos_.finish();
        uv_.finish();
        nrm_.finish();
        fstart_.finish();
        cvert_.finish();
        cuv_.finish();
        cnrm_.finish();
        fmat_.finish();
    }

    LineReader& in_;
    PolygonSoup& out_;
    Appender<Vec3f> pos_;
    Appender<Vec2f> uv_;
    Appender<Vec3f> nrm_;
    Appender<uint32_t> fstart_, cvert_, cuv_, cnrm_;
    Appender<uint16_t> fmat_;
    bool use_uv_ = false, use_nrm_ = false, use_mat_ = false;
    uint16_t material_ = 0;
    std::unordered_map<std::string, uint16_t> material_index_;
    ForwardRef fwd_v_, fwd_vt_, fwd_vn_;
    std::vector<uint32_t> line_verts_;
    Status err_;
};

// Text output through fixed line buffers: numbers with std::to_chars (shortest round trip).
class ObjOut {
public:
    explicit ObjOut(AtomicFile& f) : f_(f) {}
    ObjOut& text(std::string_view s) {
        if (s.size() > sizeof(buf_) / 2) {  // a very long name: straight through
            flush();
            f_.write(s);
            return *this;
        }
        room(s.size());
        std::memcpy(p_, s.data(), s.size());
        p_ += s.size();
        return *this;
    }
    ObjOut& num(float v) {
        room(32);
        *p_++ = ' ';
        p_ = std::to_chars(p_, end(), v).ptr;
        return *this;
    }
    ObjOut& index(uint32_t v) {  // 0-based in, 1-based out
        room(16);
        p_ = std::to_chars(p_, end(), uint64_t(v) + 1).ptr;
        return *this;
    }
    void flush() {
        f_.write(buf_, size_t(p_ - buf_));
        p_ = buf_;
    }

private:
    char* end() { return buf_ + sizeof(buf_); }
    void room(size_t n) {
        if (size_t(end() - p_) < n) flush();
    }
    AtomicFile& f_;
    char buf_[1 << 16];
    char* p_ = buf_;
};

}  // namespace

Status read_obj(const std::string& path, PolygonSoup& out, const ReadSettings& settings) {
    out = PolygonSoup();
    LineReader in;
    Status st = in.open(path);
    if (!st) return st;
    in.on_progress(settings.progress);
    st = fill_soup(settings.scratch, settings.scratch_prefix, path, out, [&] { return ObjReader(in, out).run(); });
    if (!st) out = PolygonSoup();
    return st;
}

Status write_obj(const std::string& path, const PolygonSoup& soup) {
    Status st = check_soup(soup, path);
    if (!st) return st;
    AtomicFile f;
    st = f.open(path);
    if (!st) return st;
    ObjOut o(f);
    o.text("# written by qlod\n");
    if (!soup.material_library.empty()) o.text("mtllib ").text(soup.material_library).text("\n");
    for (const Vec3f& v : soup.positions) o.text("v").num(v.x).num(v.y).num(v.z).text("\n");
    for (const Vec2f& t : soup.uvs) o.text("vt").num(t.x).num(t.y).text("\n");
    for (const Vec3f& n : soup.normals) o.text("vn").num(n.x).num(n.y).num(n.z).text("\n");
    const bool has_uv = !soup.corner_uv.empty(), has_nrm = !soup.corner_nrm.empty();
    const bool has_mat = !soup.face_material.empty();
    uint32_t material = kInvalid;
    for (size_t f = 0; f < soup.num_faces(); ++f) {
        if (has_mat && soup.face_material[f] != material) {
            material = soup.face_material[f];
            const std::string& name = soup.materials[material];
            o.text("usemtl ").text(name.empty() ? std::string_view("default") : std::string_view(name)).text("\n");
        }
        o.text("f");
        for (uint32_t c = soup.face_start[f]; c < soup.face_start[f + 1]; ++c) {
            const uint32_t t = has_uv ? soup.corner_uv[c] : kInvalid;
            const uint32_t n = has_nrm ? soup.corner_nrm[c] : kInvalid;
            o.text(" ").index(soup.corner_vert[c]);
            if (t != kInvalid || n != kInvalid) o.text("/");
            if (t != kInvalid) o.index(t);
            if (n != kInvalid) o.text("/").index(n);
        }
        o.text("\n");
    }
    for (size_t i = 0; i + 1 < soup.feature_edges.size(); i += 2)
        o.text("l ").index(soup.feature_edges[i]).text(" ").index(soup.feature_edges[i + 1]).text("\n");
    o.flush();
    return f.commit();
}

Status write_store_obj(const std::string& path, const QuadStore& s, const std::string& scratch_dir) {
    if (!s.he_uv.empty() || !s.he_nrm.empty())
        return Status::error(ErrorKind::usage, path + ": write_store_obj: the store has texture coordinates or "
                                                      "normals (write store_to_soup's soup instead)");
    const uint32_t nv = s.num_vertices(), nf = s.num_faces();
    // Vertex v's OBJ index: its rank among the live vertices, as store_to_soup numbers them.
    Column<uint32_t> vmap;
    const std::string map_path = scratch_dir.empty() ? std::string() : scratch_dir + "/obj-vertex-map.col";
    struct Remove {
        const std::string& p;
        ~Remove() {
            std::error_code ec;
            if (!p.empty()) std::filesystem::remove(p, ec);
        }
    } remove_map{map_path};
    if (!map_path.empty()) {
        if (Status st = vmap.create_file(map_path, nv, "obj-vertex-map"); !st) return st;
    } else if (!vmap.try_resize(nv)) {
        return Status::error(ErrorKind::budget, path + ": out of memory for the vertex numbering");
    }
    AtomicFile f;
    if (Status st = f.open(path); !st) return st;
    ObjOut o(f);
    o.text("# written by qlod\n");
    if (!s.material_library.empty()) o.text("mtllib ").text(s.material_library).text("\n");
    uint32_t n = 0;
    for (uint32_t v = 0; v < nv; ++v) {
        if (s.vertex_dead(v)) continue;
        vmap[v] = n++;
        const Vec3f p = s.v_pos[v];
        o.text("v").num(p.x).num(p.y).num(p.z).text("\n");
    }
    const bool has_mat = !s.f_material.empty();
    uint32_t material = kInvalid;
    for (uint32_t q = 0; q < nf; ++q) {
        if (s.face_dead(q)) continue;
        if (has_mat && s.f_material[q] != material) {
            material = s.f_material[q];
            const std::string& name = material < s.materials.size() ? s.materials[material] : std::string();
            o.text("usemtl ").text(name.empty() ? std::string_view("default") : std::string_view(name)).text("\n");
        }
        o.text("f");
        for (uint32_t k = 0; k < 4; ++k) o.text(" ").index(vmap[s.he_vert[4 * q + k]]);
        o.text("\n");
    }
    // Each feature edge once (QuadStore::lists_feature_edge, store_to_soup's rule), in face order.
    if (!s.he_flags.empty())
        for (uint32_t q = 0; q < nf; ++q) {
            if (s.face_dead(q)) continue;
            for (uint32_t k = 0; k < 4; ++k)
                if (s.lists_feature_edge(4 * q + k))
                    o.text("l ").index(vmap[s.he_vert[4 * q + k]]).text(" ").index(vmap[s.he_vert[4 * q + ((k + 1) & 3)]]).text("\n");
        }
    o.flush();
    return f.commit();
}

}  // namespace qlod
