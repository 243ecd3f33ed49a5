// parvo/vec.h — 3-vectors in double, for the seed scenes and shading. (layer: core)
//
//   parvo::Vec3 n = normalize(cross(b - a, c - a));
//   double lambert = std::max(0.0, dot(n, l));
//
// Pitfalls: normalize() of a zero vector returns it unchanged (no NaN).
#pragma once
#include <cmath>

namespace parvo {

struct Vec3 {
    double x = 0, y = 0, z = 0;
    Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    Vec3 operator-() const { return {-x, -y, -z}; }
    Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
    Vec3 operator*(const Vec3& o) const { return {x * o.x, y * o.y, z * o.z}; }  // per component
    Vec3& operator+=(const Vec3& o) { return *this = *this + o; }
    double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }  // axis loops
    double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    bool operator==(const Vec3&) const = default;
};

inline Vec3 operator*(double s, const Vec3& a) { return a * s; }

inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(const Vec3& a) {
    const double l = length(a);
    return l > 0 ? a * (1.0 / l) : a;
}
// The mirror direction of l about n (both unit): R = 2(N·L)N − L.
inline Vec3 reflect(const Vec3& l, const Vec3& n) { return n * (2 * dot(n, l)) - l; }

}  // namespace parvo
