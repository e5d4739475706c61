// SPDX-License-Identifier: MIT
// The PLY header (Turk 1994), read once for both PLY readers: the in-core reader (ply.h), which keeps
// positions, normals, UVs, faces and feature edges, and the out-of-core stream (ply_stream.h), which
// keeps positions and quads. parse_header() reads every line up to end_header, gives each property the
// role a reader takes it for, and checks the declared counts against the bytes that follow before
// anything is allocated (each ASCII value takes at least 2 bytes, each binary one its size), so a
// header that lies about huge counts fails at once. Errors are "PATH:LINE: what is wrong".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "line_reader.h"
#include "status.h"

namespace qlod::ply {

enum class Type : uint8_t { none, i8, u8, i16, u16, i32, u32, f32, f64 };

size_t size_of(Type t);
bool is_integer(Type t);
int64_t max_of(Type t);      // the largest value of an integer type (u32's for the others)
const char* type_name(Type t);

// A binary scalar of type t at p, byte-swapped when swap, as double (integers exactly up to 2^53).
double load(const char* p, Type t, bool swap);

constexpr bool kHostBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

// What a reader does with a property.
enum class Role : uint8_t { skip, x, y, z, nx, ny, nz, u, v, indices, texcoord, edge_a, edge_b };

struct Property {
    std::string name;
    Type type = Type::none;        // scalar type, or the list's item type
    Type count_type = Type::none;  // list count type; none for a scalar
    Role role = Role::skip;
    bool list() const { return count_type != Type::none; }
};

enum class Kind : uint8_t { other, vertex, face, edge };

struct Element {
    std::string name;
    uint64_t count = 0;
    uint64_t line = 0;  // header line that declared it
    Kind kind = Kind::other;
    std::vector<Property> props;
};

enum class Format : uint8_t { ascii, binary_le, binary_be };

struct Header {
    Format format = Format::ascii;
    std::vector<Element> elements;
    uint64_t lines = 0;  // header lines, end_header included
    uint64_t nv = 0, nf = 0;
    bool vertex_normals = false, vertex_uvs = false, corner_uvs = false;
    bool swap() const { return format != Format::ascii && (format == Format::binary_be) != kHostBigEndian; }
};

// Reads the header from in (left at the first body byte). bad_input on any malformed line, a missing
// vertex element or x/y/z, a face element without an integer vertex_indices list, or counts the rest
// of the file cannot hold; the LineReader's status when reading fails.
Status parse_header(LineReader& in, Header& h);

}  // namespace qlod::ply
