// OpenEXR's ZIP byte split and delta predictor, 16 bytes at a time: SSE2 (exr_bytes_x86.cpp)
// or NEON (exr_bytes_neon.cpp); other architectures do it all in the callers' byte loops. Each
// function does a prefix of the work and returns where the caller's byte loop continues; the
// bytes are integers mod 256, so every path gives the same bytes.
#pragma once
#include <cstddef>

namespace parvo::detail::exr_bytes {

#if defined(__x86_64__) || defined(__aarch64__)
// s[i] += s[i-1] - 128 (mod 256) for i = 1, 2, ... in order; returns the first i not done.
std::size_t undo_predictor(unsigned char* s, std::size_t n);
// out[2k] = s[k], out[2k+1] = s[half+k] for k < the returned count (at most n/2).
std::size_t interleave(const unsigned char* s, std::size_t half, std::size_t n, unsigned char* out);
// s[k] = data[2k], s[half+k] = data[2k+1] for k < the returned count (at most n/2).
std::size_t split(const unsigned char* data, std::size_t half, std::size_t n, unsigned char* s);
// s[j] = s[j] - s[j-1] + 128 for j from n-1 down to the returned i (exclusive of j < i).
std::size_t delta(unsigned char* s, std::size_t n);
#else
inline std::size_t undo_predictor(unsigned char*, std::size_t) { return 1; }
inline std::size_t interleave(const unsigned char*, std::size_t, std::size_t, unsigned char*) { return 0; }
inline std::size_t split(const unsigned char*, std::size_t, std::size_t, unsigned char*) { return 0; }
inline std::size_t delta(unsigned char*, std::size_t n) { return n; }
#endif

}  // namespace parvo::detail::exr_bytes
