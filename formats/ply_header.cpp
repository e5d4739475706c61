// SPDX-License-Identifier: MIT
// The PLY header, shared by the two PLY readers. See ply_header.h.
#include "ply_header.h"

#include <algorithm>
#include <cstring>
#include <string_view>

#include "text_scan.h"

namespace qlod::ply {

namespace {

using scan::describe;
using scan::skip_space;
using scan::skip_token;

Type parse_type(std::string_view s) {
    if (s == "char" || s == "int8") return Type::i8;
    if (s == "uchar" || s == "uint8") return Type::u8;
    if (s == "short" || s == "int16") return Type::i16;
    if (s == "ushort" || s == "uint16") return Type::u16;
    if (s == "int" || s == "int32") return Type::i32;
    if (s == "uint" || s == "uint32") return Type::u32;
    if (s == "float" || s == "float32") return Type::f32;
    if (s == "double" || s == "float64") return Type::f64;
    return Type::none;
}

std::vector<std::string_view> split(std::string_view line) {
    std::vector<std::string_view> t;
    const char* p = line.data();
    const char* e = p + line.size();
    for (p = skip_space(p, e); p < e; p = skip_space(p, e)) {
        const char* q = skip_token(p, e);
        t.emplace_back(p, size_t(q - p));
        p = q;
    }
    return t;
}

class HeaderParser {
public:
    HeaderParser(LineReader& in, Header& h) : in_(in), h_(h) {}

    Status run() {
        std::string_view line;
        if (!in_.next_line(line)) return in_.status() ? fail(1, "file ends inside the header") : in_.status();
        auto first = split(line);
        if (first.size() != 1 || first[0] != "ply") return fail(1, "not a PLY file (the first line is not 'ply')");
        bool have_format = false, ended = false;
        while (!ended && in_.next_line(line)) {
            const uint64_t ln = in_.line_number();
            auto t = split(line);
            if (t.empty()) continue;
            if (t[0] == "comment" || t[0] == "obj_info") continue;
            if (t[0] == "end_header") {
                ended = true;
            } else if (t[0] == "format") {
                if (have_format) return fail(ln, "a second format line");
                if (t.size() != 3) return fail(ln, "format line needs a format and a version");
                if (t[1] == "ascii") h_.format = Format::ascii;
                else if (t[1] == "binary_little_endian") h_.format = Format::binary_le;
                else if (t[1] == "binary_big_endian") h_.format = Format::binary_be;
                else return fail(ln, "unknown format '" + std::string(t[1]) + "'");
                if (t[2] != "1.0" && t[2] != "1") return fail(ln, "unsupported PLY version '" + std::string(t[2]) + "'");
                have_format = true;
            } else if (t[0] == "element") {
                uint64_t n;
                if (t.size() != 3) return fail(ln, "element line needs a name and a count");
                if (!scan::parse_uint_token(t[2].data(), t[2].data() + t[2].size(), n))
                    return fail(ln, "element count '" + std::string(t[2]) + "' is not a non-negative integer");
                Element el;
                el.name = std::string(t[1]);
                el.count = n;
                el.line = ln;
                h_.elements.push_back(std::move(el));
            } else if (t[0] == "property") {
                if (h_.elements.empty()) return fail(ln, "property before any element");
                Property p;
                if (t.size() == 5 && t[1] == "list") {
                    p.count_type = parse_type(t[2]);
                    p.type = parse_type(t[3]);
                    p.name = std::string(t[4]);
                    if (p.count_type == Type::none) return fail(ln, "unknown list count type '" + std::string(t[2]) + "'");
                    if (!is_integer(p.count_type)) return fail(ln, "list count type '" + std::string(t[2]) + "' is not an integer type");
                    if (p.type == Type::none) return fail(ln, "unknown property type '" + std::string(t[3]) + "'");
                } else if (t.size() == 3 && t[1] != "list") {
                    p.type = parse_type(t[1]);
                    p.name = std::string(t[2]);
                    if (p.type == Type::none) return fail(ln, "unknown property type '" + std::string(t[1]) + "'");
                } else {
                    return fail(ln, "malformed property line");
                }
                h_.elements.back().props.push_back(std::move(p));
            } else {
                return fail(ln, "unknown header line starting with " + describe(t[0].data(), t[0].data() + t[0].size()));
            }
        }
        if (!in_.status()) return in_.status();
        if (!ended) return fail(in_.line_number() + 1, "file ends inside the header (no end_header line)");
        if (!have_format) return fail(in_.line_number(), "the header has no format line");
        h_.lines = in_.line_number();
        return assign_roles();
    }

private:
    Status fail(uint64_t line, const std::string& what) {
        return Status::bad_input(in_.path() + ":" + std::to_string(line) + ": " + what);
    }

    static Property* find(Element& el, const char* name) {
        for (Property& p : el.props)
            if (p.name == name) return &p;
        return nullptr;
    }

    Status assign_roles() {
        bool have_vertex = false, have_face = false, have_edge = false;
        for (Element& el : h_.elements) {
            if (el.name == "vertex") {
                if (have_vertex) return fail(el.line, "a second vertex element");
                have_vertex = true;
                el.kind = Kind::vertex;
                h_.nv = el.count;
                const char* xyz[] = {"x", "y", "z"};
                const Role roles[] = {Role::x, Role::y, Role::z};
                for (int i = 0; i < 3; ++i) {
                    Property* p = find(el, xyz[i]);
                    if (!p) return fail(el.line, std::string("vertex element has no property '") + xyz[i] + "'");
                    if (p->list()) return fail(el.line, std::string("vertex property '") + xyz[i] + "' is a list");
                    p->role = roles[i];
                }
                Property *nx = find(el, "nx"), *ny = find(el, "ny"), *nz = find(el, "nz");
                if (nx && ny && nz && !nx->list() && !ny->list() && !nz->list()) {
                    nx->role = Role::nx;
                    ny->role = Role::ny;
                    nz->role = Role::nz;
                    h_.vertex_normals = true;
                }
                const char* uv_names[][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
                for (auto& n : uv_names) {
                    Property *u = find(el, n[0]), *v = find(el, n[1]);
                    if (u && v && !u->list() && !v->list()) {
                        u->role = Role::u;
                        v->role = Role::v;
                        h_.vertex_uvs = true;
                        break;
                    }
                }
                if (h_.nv >= kInvalid) return fail(el.line, "more than 4294967294 vertices");
            } else if (el.name == "face") {
                if (have_face) return fail(el.line, "a second face element");
                have_face = true;
                el.kind = Kind::face;
                h_.nf = el.count;
                Property* p = find(el, "vertex_indices");
                if (!p) p = find(el, "vertex_index");
                if (!p || !p->list()) return fail(el.line, "face element has no list property vertex_indices");
                if (!is_integer(p->type))
                    return fail(el.line, std::string("face vertex indices have the non-integer type ") + type_name(p->type));
                p->role = Role::indices;
                Property* tc = find(el, "texcoord");
                if (tc && tc->list() && !is_integer(tc->type)) {
                    tc->role = Role::texcoord;
                    h_.corner_uvs = true;
                }
                if (h_.nf >= kInvalid) return fail(el.line, "more than 4294967294 faces");
            } else if (el.name == "edge" && !have_edge) {
                Property *a = find(el, "vertex1"), *b = find(el, "vertex2");
                if (a && b && !a->list() && !b->list() && is_integer(a->type) && is_integer(b->type)) {
                    a->role = Role::edge_a;
                    b->role = Role::edge_b;
                    el.kind = Kind::edge;
                    have_edge = true;
                }
            }
        }
        if (!have_vertex) return fail(h_.lines, "the header declares no vertex element");
        if (h_.corner_uvs && h_.vertex_uvs) {  // per-corner UVs win over per-vertex ones
            for (Element& el : h_.elements)
                for (Property& p : el.props)
                    if (p.role == Role::u || p.role == Role::v) p.role = Role::skip;
            h_.vertex_uvs = false;
        }
        return check_sizes();
    }

    // Every element needs at least a few bytes; refuse counts the rest of the file cannot hold.
    Status check_sizes() {
        const uint64_t avail = in_.remaining() + 1;  // the last line may lack its newline
        const bool ascii = h_.format == Format::ascii;
        uint64_t total = 0;
        for (const Element& el : h_.elements) {
            uint64_t min = 0;
            for (const Property& p : el.props) min += ascii ? 2 : size_of(p.list() ? p.count_type : p.type);
            if (ascii && min == 0) min = 1;  // an empty line
            if (min == 0 || el.count == 0) continue;
            if (el.count > avail / min)
                return fail(el.line, "the header declares " + std::to_string(el.count) + " " + el.name +
                                         " elements (at least " + std::to_string(min) + " bytes each) but only " +
                                         std::to_string(in_.remaining()) + " bytes follow the header");
            total += el.count * min;
            if (total > avail)
                return fail(el.line, "the declared elements need at least " + std::to_string(total) + " bytes but only " +
                                         std::to_string(in_.remaining()) + " bytes follow the header");
        }
        return Status::ok();
    }

    LineReader& in_;
    Header& h_;
};

}  // namespace

size_t size_of(Type t) {
    switch (t) {
        case Type::i8: case Type::u8: return 1;
        case Type::i16: case Type::u16: return 2;
        case Type::i32: case Type::u32: case Type::f32: return 4;
        case Type::f64: return 8;
        default: return 0;
    }
}

bool is_integer(Type t) { return t != Type::none && t != Type::f32 && t != Type::f64; }

int64_t max_of(Type t) {
    switch (t) {
        case Type::i8: return 127;
        case Type::u8: return 255;
        case Type::i16: return 32767;
        case Type::u16: return 65535;
        case Type::i32: return 2147483647;
        default: return 4294967295;
    }
}

const char* type_name(Type t) {
    static const char* const names[] = {"?", "char", "uchar", "short", "ushort", "int", "uint", "float", "double"};
    return names[int(t)];
}

double load(const char* p, Type t, bool swap) {
    unsigned char b[8];
    const size_t n = size_of(t);
    std::memcpy(b, p, n);
    if (swap) std::reverse(b, b + n);
    switch (t) {
        case Type::i8: { int8_t v; std::memcpy(&v, b, 1); return v; }
        case Type::u8: return b[0];
        case Type::i16: { int16_t v; std::memcpy(&v, b, 2); return v; }
        case Type::u16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
        case Type::i32: { int32_t v; std::memcpy(&v, b, 4); return v; }
        case Type::u32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
        case Type::f32: { float v; std::memcpy(&v, b, 4); return v; }
        case Type::f64: { double v; std::memcpy(&v, b, 8); return v; }
        default: return 0;
    }
}

Status parse_header(LineReader& in, Header& h) { return HeaderParser(in, h).run(); }

}  // namespace qlod::ply
