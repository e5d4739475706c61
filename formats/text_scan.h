// SPDX-License-Identifier: MIT
// Token scanning for the text readers (OBJ, ASCII PLY, OFF), inside one line [p, e): spaces,
// integers by hand, floats with fast_float (Lemire, "Number parsing at a gigabyte per second",
// 2021), newline counting with SSE2. Internal to formats/*.cpp; every parser returns the end of
// what it consumed, or null when the text there is not what was asked for.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

#include <fast_float/fast_float.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace qlod::scan {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

inline const char* skip_space(const char* p, const char* e) {
    while (p < e && is_space(*p)) ++p;
    return p;
}

inline const char* skip_token(const char* p, const char* e) {
    while (p < e && !is_space(*p)) ++p;
    return p;
}

// True when p is at the end of a token (end of line or a space).
inline bool token_ends(const char* p, const char* e) { return p == e || is_space(*p); }

// A float with an optional leading '+', followed by the end of the token. inf and nan parse (the
// callers reject them with their own message); overflow gives an infinity.
inline const char* parse_float(const char* p, const char* e, float& v) {
    if (p < e && *p == '+') ++p;
    auto r = fast_float::from_chars(p, e, v);
    if (r.ec != std::errc() || !token_ends(r.ptr, e)) return nullptr;
    return r.ptr;
}

// Digits only (no sign), at most 19 of them; not checked for a token end.
inline const char* parse_digits(const char* p, const char* e, uint64_t& v) {
    const char* s = p;
    uint64_t x = 0;
    while (p < e) {
        unsigned d = unsigned(*p) - unsigned('0');
        if (d > 9) break;
        x = x * 10 + d;
        ++p;
    }
    if (p == s || p - s > 19) return nullptr;
    v = x;
    return p;
}

// An optionally signed integer; not checked for a token end (OBJ uses '/' after indices).
inline const char* parse_int(const char* p, const char* e, int64_t& v) {
    bool neg = false;
    if (p < e && (*p == '-' || *p == '+')) neg = *p++ == '-';
    uint64_t u;
    p = parse_digits(p, e, u);
    if (!p || u > uint64_t(INT64_MAX)) return nullptr;
    v = neg ? -int64_t(u) : int64_t(u);
    return p;
}

// An unsigned integer followed by the end of the token.
inline const char* parse_uint_token(const char* p, const char* e, uint64_t& v) {
    if (p < e && *p == '+') ++p;
    p = parse_digits(p, e, v);
    return p && token_ends(p, e) ? p : nullptr;
}

// The token at p, quoted for an error message: at most 24 characters, bytes outside printable
// ASCII as \xNN; "end of line" when there is none.
inline std::string describe(const char* p, const char* e) {
    p = skip_space(p, e);
    if (p == e) return "end of line";
    std::string s = "'";
    const char* t = skip_token(p, e);
    for (const char* q = p; q < t && q < p + 24; ++q) {
        unsigned char c = static_cast<unsigned char>(*q);
        if (c >= 32 && c < 127) {
            s += char(c);
        } else {
            static const char* hex = "0123456789abcdef";
            s += "\\x";
            s += hex[c >> 4];
            s += hex[c & 15];
        }
    }
    if (t > p + 24) s += "...";
    return s + "'";
}

// Number of '\n' in [p, e).
inline uint64_t count_newlines(const char* p, const char* e) {
    uint64_t n = 0;
#if defined(__SSE2__)
    const __m128i nl = _mm_set1_epi8('\n');
    while (e - p >= 16 * 255) {
        // Up to 255 rounds of byte counters before they could overflow.
        __m128i acc = _mm_setzero_si128();
        for (int i = 0; i < 255; ++i, p += 16) {
            __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
            acc = _mm_sub_epi8(acc, _mm_cmpeq_epi8(v, nl));
        }
        __m128i sums = _mm_sad_epu8(acc, _mm_setzero_si128());
        n += uint64_t(_mm_cvtsi128_si64(sums)) + uint64_t(_mm_cvtsi128_si64(_mm_unpackhi_epi64(sums, sums)));
    }
    while (e - p >= 16) {
        __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
        n += uint64_t(__builtin_popcount(unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(v, nl)))));
        p += 16;
    }
#endif
    for (; p < e; ++p) n += *p == '\n';
    return n;
}

}  // namespace qlod::scan
